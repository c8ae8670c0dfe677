vision: [1, 2
