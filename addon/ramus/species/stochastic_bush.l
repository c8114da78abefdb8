/* Stochastic bush: ABOP figure 1.27. Each F picks one of three productions; the seed picks the
   bush, so every seed is a different plant of the same species. */
angle increment: 25.7
width scale: 0.5
seed: 1
derivation length: 5
axiom: F
F --> F[+F]F[-F]F : 0.33
F --> F[+F]F : 0.33
F --> F[-F]F : 0.34
endlsystem
