# A pose and its 6x6 covariance (row-major; x, y, z, rotation about X, Y, Z).
Pose pose
float64[36] covariance
