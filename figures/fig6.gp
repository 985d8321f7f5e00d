# Fig. 6: staggered array of fibres (panels in fibres.gp). jamfe's cell is
# the rectangular cell of the staggered lattice (4 quarter-fibres and one
# whole fibre), twice the paper's parallelogram (docs/theory.md).
name = 'fig6'
geo = 'staggered'
fig = '6'
label = 'staggered array of fibres'
load 'fibres.gp'
