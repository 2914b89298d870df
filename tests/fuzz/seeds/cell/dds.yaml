name: c
scene: ../scenes/liver.yaml
loop_rate_hz: 1000
realtime: {policy: best_effort, priority: 80, cpu: 1, mlockall: false}
dds: {config_file: ../dds/loopback.xml, domain_id: 7, topic_prefix: cell_a, stats_period_s: 1.0}
