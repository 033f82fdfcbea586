growing:
  ? [a]
  : 1
