units: km
translation: [1e5, 0, 0]
quaternion_wxyz: [0, 0, 0, 0]
