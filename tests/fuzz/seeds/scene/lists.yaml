mesh: box.msh
material: {model: linear, young_modulus: 2e4, poisson_ratio: 0.45}
fixed: [{physical_group: xmin}, {box: [0, 0, 0, 0.1, 0.0, 0.05]}]
candidates: {nodes: [27, 9]}
features: [{physical_group: zmax}, {nodes: [3, 6]}]
