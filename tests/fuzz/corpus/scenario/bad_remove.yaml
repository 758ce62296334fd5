events:
  - {step: 5, remove: 9}
