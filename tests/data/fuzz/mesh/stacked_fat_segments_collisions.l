axiom:*0ABÿÿÿÿÿÿÿÿÿÿÿTÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿL --> [+G][[ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ¹¹¹¹¹¹¹¹d¹¹¹¹¹¹¹¹¹¹¹A¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹¹½¹¹™?FÒ¸¢õ¸ß-->ø F[+X]F[-A --> I[/axiom:* ABÿÿÿL]=I --> IN
homomorphism
maximum depth: 2
L --> [+G][/-G]
G -->[ F[+XTF[ÿG#GGG#GGGGGGGGGGGGGGgGGGGGGGGGþGGGGGMGGGGGGGGGõGGG¹¹¹GGGGÿÿÿÿ#ÿÿÿÿ¹