# exo-learner (installed as <prefix>/etc/hualex/learner.yaml). It may run on another machine: then use
# transport: udp with interfaces/peers of that network, or participant_profile: exo_network.
plant: hualex
joints: 4
# updates_per_second: the preset (the experiments' updates per RL step)
policy_period_ms: 500
checkpoint: /var/lib/hualex/learner.ckpt
checkpoint_period_s: 10
# Network, scales and action box: the plant's preset (the settings Table C1 was measured with).
domain: 0
topic_prefix: exo
log_level: info
