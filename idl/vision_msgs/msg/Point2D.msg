# A point in the image plane [px].
float64 x
float64 y
