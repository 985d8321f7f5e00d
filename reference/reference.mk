# reference/reference.mk - the reference curves of issue 18 (reference/README.md)
#
#   make reference [-jN]          the committed dataset (below)
#   make reference [-jN] REF_SETS=paper,alt REF_GEOMS=layers,square-R0,...
#   make reference-table          the convergence table of reference/*.csv
#   make reference-clean          remove the cached runs (build/reference)
#
# Included from the Makefile (`include reference/reference.mk`), or run on
# its own: `make -f reference/reference.mk reference` (then build/jamfe must
# exist). One make target per case (reference/<case>.csv), so `make -jN
# reference` runs N cases at once; each case runs its jamfe runs one after
# the other, single-threaded. The runs are cached in build/reference/<case>/
# (delete a case's directory to recompute it). Without REF_SETS and
# REF_GEOMS: all 158 cases (about 2.6 hours of CPU). REF_SETS:
# paper, alt (default both when REF_GEOMS is given); REF_GEOMS: layers
# (default when REF_SETS is given), square-R0, square-R0.5, square-R1,
# staggered-R0, staggered-R0.5, staggered-R1, or all.
# Share the machine: `nice -n 15 make -j2 reference`.

REF_PY      = python3 reference/make_reference.py
REF_JAMFE   = build/reference/jamfe
, := ,
REF_ALL     = layers square-R0 square-R0.5 square-R1 staggered-R0 staggered-R0.5 staggered-R1
# the cases of sets $(1) and cells $(2) (space-separated), as
# `make_reference.py --list` names them (no python at parse time)
REF_MODES_layers = xx-tens xx-comp yy-tens yy-comp xy yx xz
REF_MODES_fibres = xx-tens xx-comp xy xz yx yy-tens yy-comp yz zx zy zz-tens zz-comp
ref_cases = $(foreach s,$(1),$(foreach g,$(2),$(foreach m,$(if $(filter layers,$(g)),$(REF_MODES_layers),$(REF_MODES_fibres)),$(s)-$(g)-$(m))))
ifeq ($(origin REF_SETS)$(origin REF_GEOMS),undefinedundefined)
# the committed dataset (reference/README.md): every cell at both
# parameter sets
REF_CASES  := $(call ref_cases,paper alt,$(REF_ALL))
else
REF_SETS   ?= paper,alt
REF_GEOMS  ?= layers
REF_CASES  := $(call ref_cases,$(subst $(,), ,$(REF_SETS)),$(if $(filter all,$(REF_GEOMS)),$(REF_ALL),$(subst $(,), ,$(REF_GEOMS))))
endif
REF_CSV     = $(addprefix reference/,$(addsuffix .csv,$(REF_CASES)))

.PHONY: reference reference-table reference-clean

reference: $(REF_CSV)
	@echo "reference: $(words $(REF_CSV)) cases in reference/ (the table: make reference-table)"

# a copy of the CLI, made once, so that a rebuild of build/jamfe during the
# runs does not mix two versions (`make reference-clean` drops it with the
# cached runs; the next `make reference` copies the current build/jamfe)
$(REF_JAMFE):
	@test -x build/jamfe || { echo "reference: build/jamfe is missing (make build/jamfe)"; exit 1; }
	@mkdir -p $(dir $@)
	cp build/jamfe $@

# order-only: a newer build/jamfe or script does not recompute committed
# cases (remove reference/<case>.csv, and build/reference/<case>/ to rerun
# its jamfe runs too; `python3 reference/make_reference.py --case C
# --assemble-only` rebuilds a CSV from the cached runs)
reference/%.csv: | reference/make_reference.py $(REF_JAMFE)
	OPENBLAS_NUM_THREADS=1 $(REF_PY) --case $* --jamfe $(REF_JAMFE) --work build/reference --out reference

reference-table:
	@$(REF_PY) --table

reference-clean:
	rm -rf build/reference
