/* Bracketed plant: ABOP figure 1.24d (edge rewriting with a branching apex X). */
angle increment: 20
width scale: 0.6
derivation length: 6
axiom: X
X --> F[+X]F[-X]+X
F --> FF
endlsystem
