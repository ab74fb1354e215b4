unknown_key: 1
