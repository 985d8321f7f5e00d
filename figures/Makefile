# The paper's Figs. 2, 4 and 6, computed with the jamfe CLI and drawn with
# gnuplot (README.md is the gallery). From the top directory: make -j2 figures
#
#   make            every figure (out/*.png, out/*.svg or .pdf, out/*.csv),
#                   out/summary.txt (key numbers), out/times.txt (run times)
#   make fig2ab fig2c fig2d fig4 fig6     one figure
#   make runs       only the computations (data/)
#   make units      print the command of every unit of work, one a line
#                   (a cluster job array runs one line per task: README.md)
#   make clean      remove data/, out/ and build/
#
# Each computation is one unit of work (run.sh): one CLI process that runs
# Step C once and then its modes, all branching from that state, into its own
# directory data/<run>/ (the mode CSVs, stepC.state, run.log, time). They are
# independent, so make -jN runs N at a time; the slowest are listed first.

JAMFE   ?= ../build/jamfe
GNUPLOT ?= gnuplot
CC      ?= gcc
CFLAGS   = -std=c99 -Wall -Wextra -Wpedantic -Werror -O2
LIBS     = -llapack -lblas -lm
# one BLAS thread per process: make -j decides the parallelism
export OPENBLAS_NUM_THREADS = 1

D = data
O = out
# modes in the order they run in one process: the in-plane shear modes, the
# slow or unstable ones, last, so that stopping one (run.sh) rarely needs a
# new process (and a new Step C) for the modes after it
ALL9   = xx yy zz zx zy xz yz xy yx
NORMAL = xx yy zz
SHEAR  = zx zy xz yz xy yx
LAYER5 = xx yy xz xy yx
# curves: 20 points to F^d - 1 = +-0.01; zoom runs resolve the pre-yield
# regime (with elastic slip the layers yield near F^d - 1 = 2e-4) with 20
# points to 1e-3
MAIN = --strain 0.01 --points 20
NEG  = --strain -0.01 --points 20
ZOOM = --strain 0.001 --points 20
# Fig. 2d: displacement from the end of Step C magnified this many times
SCALE = 10
# CPU time allowed to one mode (s; 0 = none): a mode still running then is
# stopped where it got, marked in its figure (run.sh)
export BUDGET ?= 60

FIBRES  = $(foreach g,staggered square,$(foreach r,0.5 1 0,$(g)-R$(r)))
FIBRUNS = $(foreach f,$(FIBRES),$(D)/$(f)/pos/done $(D)/$(f)/neg/done $(D)/$(f)/zoom/done)
LAYRUNS = $(foreach c,super master,$(foreach k,pos neg zoom,$(D)/layers-$(c)/$(k)/done))
SWEEP_P  = 25000 50000 75000 101000
SWEEP_MU = 0.2 0.4 0.8
SWEEPRUNS = $(SWEEP_P:%=$(D)/fig2c/p%/done) $(SWEEP_MU:%=$(D)/fig2c/mu%/done)
SKETCHES = $(foreach f,$(FIBRES),$(D)/sketch/$(f).dat)

.PHONY: all runs units fig2ab fig2c fig2d fig4 fig6 clean
.DELETE_ON_ERROR:

all: fig6 fig4 fig2ab fig2c fig2d
	@./summary.sh $(filter-out $(O)/fig2c.csv,$(wildcard $(O)/fig*.csv)) >$(O)/summary.txt
	@./times.sh $(D) | tee $(O)/times.txt

runs: $(FIBRUNS) $(LAYRUNS) $(SWEEPRUNS)

units:
	@$(MAKE) --no-print-directory -nB runs | grep '^\./run\.sh'

fig2ab: $(O)/fig2ab.png
fig2c:  $(O)/fig2c.png
fig2d:  $(O)/fig2d.png
fig4:   $(O)/fig4.png
fig6:   $(O)/fig6.png

# ------------------------------------------------------------ computations
# data/square-R0.5/pos: geometry square, R = 0.5 t
geo = --geometry $(firstword $(subst -R, ,$(1))) --R $(lastword $(subst -R, ,$(1)))

$(D)/%/pos/done: run.sh $(JAMFE)
	./run.sh $(JAMFE) $(@D) "$(ALL9)" $(call geo,$*) $(MAIN)
$(D)/%/neg/done: run.sh $(JAMFE)
	./run.sh $(JAMFE) $(@D) "$(NORMAL)" $(call geo,$*) $(NEG)
$(D)/%/zoom/done: run.sh $(JAMFE)
	./run.sh $(JAMFE) $(@D) "$(SHEAR)" $(call geo,$*) $(ZOOM)

# layers: the 5 independent modes (xx = zz, xy = zy, xz = zx, yx = yz);
# shear in both signs (odd), super-cell and master cell
$(D)/layers-%/pos/done: run.sh $(JAMFE)
	./run.sh $(JAMFE) $(@D) "$(LAYER5)" --geometry layers --cell $* $(MAIN)
$(D)/layers-%/neg/done: run.sh $(JAMFE)
	./run.sh $(JAMFE) $(@D) "$(LAYER5)" --geometry layers --cell $* $(NEG)
$(D)/layers-%/zoom/done: run.sh $(JAMFE)
	./run.sh $(JAMFE) $(@D) "xy yx xz" --geometry layers --cell $* $(ZOOM)

# Fig. 2c: layers xy, pressure sweep at mu = 0.6 and friction sweep at 101 kPa
$(D)/fig2c/p%/done: run.sh $(JAMFE)
	./run.sh $(JAMFE) $(@D) xy --geometry layers --p $* --mu 0.6 --strain 0.01 --points 10
$(D)/fig2c/mu%/done: run.sh $(JAMFE)
	./run.sh $(JAMFE) $(@D) xy --geometry layers --p 101000 --mu $* --strain 0.01 --points 10

# ------------------------------------------------------------ mesh pictures
build/snapshot: snapshot.c ../jamfe.h
	@mkdir -p build
	$(CC) $(CFLAGS) snapshot.c -o $@ $(LIBS)

# RVE sketches (Figs. 3c/4a, 5c/6a): z = 0 cross-section of the reference
# mesh with its 8 in-plane neighbours
$(D)/sketch/%.dat: build/snapshot
	@mkdir -p $(@D)
	build/snapshot $(call geo,$*) --reference --section --images 9 --out $(D)/sketch/$*

# Fig. 2d: the super-cell at F^d_ij = delta_ij +- 0.01, each mode run from
# the Step C restart file of the layers curves
# (plus: F^d_ij = delta_ij + 0.01, minus: - 0.01)
$(D)/fig2d/%/done: build/snapshot $(D)/layers-super/pos/done
	@mkdir -p $(@D); t0=$$(date +%s.%N); \
	build/snapshot --geometry layers --state $(D)/layers-super/pos/stepC.state --mode $(LAYER5) \
	  --strain $(if $(filter minus,$*),-,)0.01 --scale $(SCALE) --cut 1 1 1 --out $(@D)/ >$(@D)/run.log 2>&1 \
	  || { cat $(@D)/run.log; exit 1; }; \
	awk -v a=$$t0 -v b=$$(date +%s.%N) 'BEGIN { printf "%.1f\n", b - a }' >$(@D)/time; \
	times >$(@D)/cpu; awk 'END { s = 0; for (i = 1; i <= 2; i++) { split($$i, w, "m"); s += w[1] * 60 + w[2] } \
	  printf "%.1f\n", s }' $(@D)/cpu >$(@D)/cpu.tmp && mv $(@D)/cpu.tmp $(@D)/cpu
	@touch $@

# ------------------------------------------------------------ figures
PANEL = ./panel.sh
FIG = $(GNUPLOT) -e "fmt='png'" $(1) && $(GNUPLOT) -e "fmt='svg'" $(1)

$(O)/fig2ab.png: fig2ab.gp style.gp panel.sh $(LAYRUNS)
	@mkdir -p $(O)
	$(PANEL) $(O)/fig2a.csv "Fig. 2a, layers, normal modes xx and yy" "xx yy" \
	  super=$(D)/layers-super/neg,$(D)/layers-super/pos master=$(D)/layers-master/neg,$(D)/layers-master/pos
	$(PANEL) $(O)/fig2b.csv "Fig. 2b, layers, shear modes xy, xz, yx (zoom runs near the origin included)" "xy xz yx" \
	  super=$(D)/layers-super/neg,$(D)/layers-super/pos,$(D)/layers-super/zoom \
	  master=$(D)/layers-master/neg,$(D)/layers-master/pos,$(D)/layers-master/zoom
	$(call FIG,fig2ab.gp)

$(O)/fig2c.png: fig2c.gp style.gp yield.sh $(SWEEPRUNS)
	@mkdir -p $(O)
	./yield.sh $(O)/fig2c.csv $(SWEEPRUNS:%/done=%)
	$(call FIG,fig2c.gp)

$(O)/fig2d.png: fig2d.gp style.gp $(D)/fig2d/plus/done $(D)/fig2d/minus/done
	@mkdir -p $(O)
	$(GNUPLOT) -e "fmt='png'" fig2d.gp && $(GNUPLOT) -e "fmt='pdf'" fig2d.gp

# Figs. 4 and 6: panels b..j are the modes xx xy xz / yx yy yz / zx zy zz
LETTERS = b c d e f g h i j
PANELS  = xx xy xz yx yy yz zx zy zz
define fibre_figure
$(O)/fig$(1).png: fig$(1).gp fibres.gp style.gp panel.sh $(filter $(D)/$(2)-%,$(FIBRUNS)) $(filter $(D)/sketch/$(2)-%,$(SKETCHES))
	@mkdir -p $(O)
	@set -e; set -- $(PANELS); for l in $(LETTERS); do \
	  $(PANEL) $(O)/fig$(1)$$$$l.csv "Fig. $(1)$$$$l, $(2) array, mode $$$$1, R = 0, 0.5 t, t" "$$$$1" \
	    $(foreach r,0 0.5 1,R$(r)=$(D)/$(2)-R$(r)/neg,$(D)/$(2)-R$(r)/pos,$(D)/$(2)-R$(r)/zoom); \
	  shift; done
	$$(call FIG,fig$(1).gp)
endef
$(eval $(call fibre_figure,4,square))
$(eval $(call fibre_figure,6,staggered))

clean:
	rm -rf $(D) $(O) build
