daemon: {[1]: 2}
