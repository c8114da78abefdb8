/* Homomorphism: L is drawn as a two-segment leaf, the kept word stays short */
angle increment: 30
lsystem: 1
derivation length: 3
axiom: A
A --> I[L]A
I --> II
homomorphism
maximum depth: 2
L --> [+G][-G]
G --> FF
endlsystem
