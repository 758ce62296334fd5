name:
  anything: [1, 2]
  dk: 999
