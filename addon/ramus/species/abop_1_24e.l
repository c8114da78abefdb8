/* Bracketed plant: ABOP figure 1.24e. */
angle increment: 25.7
width scale: 0.6
derivation length: 6
axiom: X
X --> F[+X][-X]FX
F --> FF
endlsystem
