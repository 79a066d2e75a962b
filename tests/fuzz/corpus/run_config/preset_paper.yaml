preset: paper
estimator:
  keyframes: {window_size: 20}
  uwb_loss: {kind: huber, scale: 0.3}
comm: {enabled: false}
