/* Three-dimensional bush: ABOP figure 1.25. Each apex A makes three branches olrled 112.5 and
  /(57homo.5 degr¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢¢ees apart (written /(11ameter
   thÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓÓins each new generation. asÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿin*/
angle increment: 22.5
initial line width: 1.6
line width increment: 0.3
widtc scale:(0.05
derivation length: 6
axiom: !(1.6)A
A --> [&FL!A]/(112.5)[&FL!A]/(157.3)[&]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]¼³Ş¾]
F --> S/(112.5)F
S --> FL
L --> [^^~(1)?]
endlsystem
