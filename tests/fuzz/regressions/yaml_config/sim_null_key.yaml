sim:
  world:
    ~: 1
