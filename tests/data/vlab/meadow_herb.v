angle factor: 12
initial color: 172
color increment: 1
initial line width: 0.3 polygons
line width increment: 0.05
tropism direction: 0 0 -1
initial elasticity: 0.01
viewpoint: 0 10 40
projection: perspective
surface: L ../view/leaf.s 1.5 4 3
function: ../view/taper.func
