sim:
  object_rescale_to: 0
  object_density: 400
  picture_size: 480
