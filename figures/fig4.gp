# Fig. 4: square array of fibres (panels in fibres.gp)
name = 'fig4'
geo = 'square'
fig = '4'
label = 'square array of fibres'
load 'fibres.gp'
