name: box
mesh: box.msh
material: {model: corotational, young_modulus: 1.0e5, poisson_ratio: 0.3, density: 1000}
fixed: {physical_group: zmin}
candidates: {auto: 3}
features: {auto: 6}
