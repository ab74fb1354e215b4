# exo-estimator (installed as <prefix>/etc/hualex/estimator.yaml).
joints: 4
jerk_density: 100000
leg_length_m: 0.9
status_period_ms: 1000
domain: 0
topic_prefix: exo
log_level: info
# Real time (README, "Real-time path"): "auto" locks memory and runs SCHED_FIFO where permitted
# (the systemd unit grants LimitRTPRIO= this priority), else logs one warning with the reason and
# runs on; "on" makes a refusal an error (exit 1). Chain order: sim-nodes 80 > gateway 70 >
# estimator 60 > controller 50 > gait 40. cpu_affinity: "" runs on every CPU.
rt: "auto"
rt_priority: 60
cpu_affinity: ""
