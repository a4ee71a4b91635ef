sensors:
  ? [a]
  : 1
