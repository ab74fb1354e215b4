# exo-gait (installed as /etc/hualex/gait.yaml).
joints: 4
load_on_fraction: 0.15
load_off_fraction: 0.08
domain: 0
topic_prefix: exo
log_level: info
# Real time (README, "Real-time path"): required on the exoskeleton -- a refused SCHED_FIFO or
# memory lock is an error (exit 1), not a warning. Chain order: sim-nodes 80 > gateway 70 >
# estimator 60 > controller 50 > gait 40. cpu_affinity: "" runs on every CPU.
rt: "on"
rt_priority: 40
cpu_affinity: ""
