{scenarios: [short.yaml, three_drone], seeds: 3, windows: [5, 10], pruning: true, strategies: schur, estimator: {keyframes: {td0_m: 0.3}}, comm: {loss_rate: 0.1}}
