# exo-gateway (installed as <prefix>/etc/hualex/gateway.yaml): CAN <-> DDS for the four node controllers.
# On the exoskeleton: socketcan://can0 (the kernel must have CAN support); the simulated cluster
# uses the loopback multicast bus udp://239.0.0.1:47000.
can_bus: socketcan://can0
joints: 4
node_timeout_ms: 10
command_timeout_ms: 20
cycle_timeout_ms: 1.5
status_period_ms: 1000
domain: 0
topic_prefix: exo
log_level: info
# Real time (README, "Real-time path"): "auto" locks memory and runs SCHED_FIFO where permitted
# (the systemd unit grants LimitRTPRIO= this priority), else logs one warning with the reason and
# runs on; "on" makes a refusal an error (exit 1). Chain order: sim-nodes 80 > gateway 70 >
# estimator 60 > controller 50 > gait 40. cpu_affinity: "" runs on every CPU.
rt: "auto"
rt_priority: 70
cpu_affinity: ""
# |torque| a command may carry, N m: one value (every joint) or one per joint (left hip, left knee,
# right hip, right knee). 0: the plant's actuator limit (HUALEX: each hydraulic actuator's peak
# over its joint's range, 243 N m; the rig: 100 N m), as exo-controller's safety supervisor.
# A command beyond it is rejected whole: every joint goes out disabled, torque 0 (counted, logged).
torque_limit_nm: [0.0]
