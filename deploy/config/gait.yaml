# exo-gait (installed as <prefix>/etc/hualex/gait.yaml).
joints: 4
load_on_fraction: 0.15
load_off_fraction: 0.08
status_period_ms: 1000
domain: 0
topic_prefix: exo
log_level: info
# Real time (README, "Real-time path"): "auto" locks memory and runs SCHED_FIFO where permitted
# (the systemd unit grants LimitRTPRIO= this priority), else logs one warning with the reason and
# runs on; "on" makes a refusal an error (exit 1). Chain order: sim-nodes 80 > gateway 70 >
# estimator 60 > controller 50 > gait 40. cpu_affinity: "" runs on every CPU.
rt: "auto"
rt_priority: 40
cpu_affinity: ""
