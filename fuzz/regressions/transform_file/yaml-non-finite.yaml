translation: [.nan, .inf, -.inf]
rotvec: [0, 0, 0]
