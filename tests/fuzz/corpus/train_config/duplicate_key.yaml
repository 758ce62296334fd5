network:
  dk: 8
  dk: 16
