domain: 7
topic_prefix: exo
name: "x"
count: 5
gain: 2.5
flag: true
list: [a, b]
