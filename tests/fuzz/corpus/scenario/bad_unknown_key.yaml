name: x
unknown: 1
