sim:
  noise:
    enabled: false
    sigma_0: 5e-04
    sigma_2: 0.002
    edge_threshold: 0.01
    edge_dropout: 0.5
    random_dropout: 0.002
    seed: 7
