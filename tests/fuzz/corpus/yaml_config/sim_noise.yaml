sim:
  noise:
    enabled: false
    sigma_0: 0.00050000000000000001
    sigma_2: 0.002
    edge_threshold: 0.01
    edge_dropout: 0.5
    random_dropout: 0.002
    seed: 7
