# exo-sim-nodes (installed as <prefix>/etc/hualex/sim-nodes.yaml): only for hualex-sim.target, the
# simulated cluster; on the exoskeleton the node controllers are hardware.
mode: realtime
plant: hualex
hualex_pilot: B
terrain: flat
model_error: 0.1
seed: 1
# The first step waits (up to 10 s) for sim_truth's readers, exo-controller's and exo-monitor's:
# a volatile data-sharing reader that matches the 1 kHz truth writer while it writes can abort in
# Fast DDS 2.9.1 (README, "A denial of service this does not stop"). exo-demo does the same.
truth_readers: 2
can_bus: udp://239.0.0.1:47000
domain: 0
topic_prefix: exo
log_level: info
# Real time (README, "Real-time path"): "auto" locks memory and runs SCHED_FIFO where permitted
# (the systemd unit grants LimitRTPRIO= this priority), else logs one warning with the reason and
# runs on; "on" makes a refusal an error (exit 1). Chain order: sim-nodes 80 > gateway 70 >
# estimator 60 > controller 50 > gait 40. cpu_affinity: "" runs on every CPU.
rt: "auto"
rt_priority: 80
cpu_affinity: ""
