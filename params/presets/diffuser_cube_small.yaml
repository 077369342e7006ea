# diffuser_cube_small: small mode's cube Diffuser twin (diffuser_small on 3 play episodes).
base: diffuser_small
data: {size: cpu, episodes: 3}
