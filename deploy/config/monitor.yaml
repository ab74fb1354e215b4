# exo-monitor (installed as <prefix>/etc/hualex/monitor.yaml). Under systemd its unit passes
# --out ${LOGS_DIRECTORY}/monitor (LogsDirectory=hualex): the same path on the real system.
joints: 4
out: /var/log/hualex/monitor
plot_period_s: 10
tracking_decimation: 10
live: false
domain: 0
topic_prefix: exo
log_level: info
