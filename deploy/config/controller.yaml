# exo-controller on the exoskeleton (installed as <prefix>/etc/hualex/controller.yaml).
# Every key is also a command-line flag (--key, '_' -> '-'); the command line wins.
plant: hualex
mode: realtime
learning: true
# Conservative gains used until a valid policy arrives and whenever it is stale or invalid.
alpha: 2.0
p: 10.0
d: 0.5
policy_timeout_s: 5.0
state_timeout_ms: 20
batch_period_ms: 100
status_period_ms: 1000
reward_k1: 1.0
reward_k2: 2.0
# Safety supervisor (README, "Safety"): limits on every command. torque_limit_nm, joint_min_rad,
# joint_max_rad and velocity_limit_rad_s are per joint: one value for every joint, or one per
# joint in the order left hip, left knee, right hip, right knee (the 1-DOF rig: one); a
# non-finite, out-of-range (beyond the range by range_fault_margin_rad) or too fast state for
# fault_persistence_ms is a fault, cleared by fault_clear_ms of good states; no gait phase for
# gait_timeout_ms (HUALEX, realtime) is passive. The small-gain check: auto enforces it on the
# 1-DOF rig and reports it on HUALEX (its stiff cuffs fail the sufficient condition at any alpha).
# 0: the plant's limits; on HUALEX from its hydraulic actuators (README, "HUALEX": per joint the
# largest torque its cylinder reaches over the joint range, and the fastest torque change).
torque_limit_nm: [0.0, 0.0, 0.0, 0.0]
torque_rate_limit_nm_per_s: 0.0
joint_min_rad: [-2.0, -2.0, -2.0, -2.0]
joint_max_rad: [2.0, 2.0, 2.0, 2.0]
soft_stop_margin_rad: 0.05
velocity_limit_rad_s: [15.0, 15.0, 15.0, 15.0]
range_fault_margin_rad: 0.2
fault_persistence_ms: 20
fault_clear_ms: 500
gait_timeout_ms: 20.0
stability_check: auto
stability_margin_min: 0.0
domain: 0
topic_prefix: exo
log_level: info
# Real time (README, "Real-time path"): "auto" locks memory and runs SCHED_FIFO where permitted
# (the systemd unit grants LimitRTPRIO= this priority), else logs one warning with the reason and
# runs on; "on" makes a refusal an error (exit 1). Chain order: sim-nodes 80 > gateway 70 >
# estimator 60 > controller 50 > gait 40. cpu_affinity: "" runs on every CPU.
rt: "auto"
rt_priority: 50
cpu_affinity: ""
