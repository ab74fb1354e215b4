# exo-learner (installed as <prefix>/etc/hualex/learner.yaml). It may run on another machine: then use
# transport: udp with interfaces/peers of that network, or participant_profile: exo_network.
plant: hualex
joints: 4
# updates_per_second: the preset (the experiments' updates per RL step)
policy_period_ms: 500
checkpoint: /var/lib/hualex/learner.ckpt
checkpoint_period_s: 10
# Network, scales and action box: the plant's preset (the settings Table C1 was measured with).
# HUALEX's actor-critic sees each joint's identity (-1 hip, +1 knee) as a 4th state: a checkpoint
# of another state size (e.g. a 3-state one from before) is refused (exit 2); start over with --fresh.
domain: 0
topic_prefix: exo
log_level: info
