count: [1
