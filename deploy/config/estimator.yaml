# exo-estimator (installed as /etc/hualex/estimator.yaml).
joints: 4
jerk_density: 100000
leg_length_m: 0.9
domain: 0
topic_prefix: exo
log_level: info
# Real time (README, "Real-time path"): required on the exoskeleton -- a refused SCHED_FIFO or
# memory lock is an error (exit 1), not a warning. Chain order: sim-nodes 80 > gateway 70 >
# estimator 60 > controller 50 > gait 40. cpu_affinity: "" runs on every CPU.
rt: "on"
rt_priority: 60
cpu_affinity: ""
