intrinsics: [1e-300, 1e-300, 1, 1]
