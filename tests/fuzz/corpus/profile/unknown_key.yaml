nope: 1
