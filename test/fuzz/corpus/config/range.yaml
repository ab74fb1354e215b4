rt_priority: 250
insecure: maybe
