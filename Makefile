# jamfe - build, test, verify, benchmark, install.
#
#   make              build the CLI (cli/, build/jamfe) and the examples (build/gcc/...)
#   make test         install missing Debian packages (as root), build the tests
#                     with gcc and clang, run them; last line "N passed, N failed"
#   make test SAN=1   the same under AddressSanitizer + UndefinedBehaviorSanitizer
#   make test TESTARGS='--only cli'   one part of the suite (tests/test_cli.c)
#   make valgrind     the test suite (quick subset) under valgrind memcheck
#   make verify       reproduce the reference values (verify/)
#   make figures      redraw the paper's Figs. 2, 4 and 6 (figures/README.md)
#   make bench        benchmarks (bench/README.md explains the figures)
#   make matrix       the convergence matrix: every geometry, mode, friction and
#                     mesh (bench/matrix.md; JOBS, TIMEOUT, QUICK=1, ONLY=regex,
#                     DETERMINISM=1: bench/matrix.py); not part of make test
#   make crosscheck   jamfe against CalculiX on the layered RVE (crosscheck/README.md)
#   make reference    the reference curves with uncertainties (reference/README.md;
#                     -jN, REF_SETS, REF_GEOMS); build/jamfe-compare compares
#                     another code's curve with them (docs/validating.md)
#   make check        the tests under ASan+UBSan, valgrind, cppcheck and clang-tidy
#   make fuzz         libFuzzer on the restart reader, the .inp reader and the CLI
#                     parser (FUZZ_SECONDS each, default 60)
#   UMFPACK=0         build without the optional sparse backend (LAPACK only)
#   make install      header and pkg-config file under PREFIX (/usr/local)

PREFIX  ?= /usr/local
CSTD     = -std=c99 -Wall -Wextra -Wpedantic -Werror
OPT     ?= -O2 -g
LAPACK   = -llapack -lblas
LIBS     = $(LAPACK) -lm
GSL      = -lgsl -lgslcblas
SAN     ?= 0
ifeq ($(SAN),1)
  OPT     = -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
  BUILD   = build/san
  RUNENV  = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 OPENBLAS_NUM_THREADS=1
else
  BUILD   = build
  RUNENV  =
endif

# OpenBLAS threads: the systems here are small (1e2-1e4 unknowns), and on a
# loaded machine (make -j2, or two jobs on two cores) its spinning threads
# made a staggered RVE run 10x slower (14 s single-threaded against > 120 s).
# Tests, verify and figures run single-threaded; set it yourself to override.
test valgrind verify figures: export OPENBLAS_NUM_THREADS ?= 1

# The optional sparse direct backend (SuiteSparse's UMFPACK, compiled in with
# -DJAMFE_UMFPACK; docs/theory.md 7.6). The CLI, verify and the clang test
# build use it; the gcc test build, the examples and bench_solver keep the
# LAPACK-only reference path. `make UMFPACK=0 ...`: nothing uses it.
UMFPACK ?= 1
ifeq ($(UMFPACK),1)
  SPARSE      = -DJAMFE_UMFPACK
  SPARSE_LIBS = -lumfpack
  PKG_SPARSE  = libsuitesparse-dev
endif

# Debian packages each group needs (installed by `deps-*` when run as root)
PKG_BUILD   = gcc make liblapack-dev libopenblas-dev $(PKG_SPARSE)
PKG_TEST    = $(PKG_BUILD) clang libgsl-dev
PKG_CHECK   = $(PKG_TEST) valgrind cppcheck clang-tidy
PKG_FIGURES = $(PKG_TEST) gnuplot-nox

TEST_SRC    = $(wildcard tests/test_*.c)
EXAMPLES    = $(patsubst examples/%.c,%,$(wildcard examples/*.c))
HDR         = jamfe.h
INP_HDR     = cli/jamfe_inp_read.h cli/jamfe_inp_write.h

.PHONY: all test valgrind verify bench matrix matrix-lapack figures crosscheck lint fuzz check install uninstall clean deps-build deps-test deps-check deps-figures

all: deps-build $(BUILD)/jamfe $(addprefix $(BUILD)/gcc/,$(EXAMPLES))

# ---------------------------------------------------------------- packages
# Each check links a probe program; missing pieces are installed with
# apt-get when we are root, otherwise the exact apt line is printed.
define need_pkgs
	@missing=""; \
	probe() { printf '%s\nint main(void){return 0;}\n' "$$1" > /tmp/jamfe-probe-$$$$.c; \
	          gcc /tmp/jamfe-probe-$$$$.c -o /tmp/jamfe-probe-$$$$ $$2 >/dev/null 2>&1; \
	          r=$$?; rm -f /tmp/jamfe-probe-$$$$ /tmp/jamfe-probe-$$$$.c; return $$r; }; \
	for p in $(1); do \
	  case $$p in \
	    gcc|make|clang|valgrind) command -v $$p >/dev/null 2>&1 || missing="$$missing $$p";; \
	    gnuplot-nox) command -v gnuplot >/dev/null 2>&1 || missing="$$missing $$p";; \
	    liblapack-dev) command -v gcc >/dev/null 2>&1 && probe "" "$(LAPACK)" || missing="$$missing $$p";; \
	    libgsl-dev) command -v gcc >/dev/null 2>&1 && probe "#include <gsl/gsl_fit.h>" "$(GSL)" || missing="$$missing $$p";; \
	    libsuitesparse-dev) command -v gcc >/dev/null 2>&1 && probe "#include <suitesparse/umfpack.h>" "-lumfpack" || missing="$$missing $$p";; \
	    *) if command -v dpkg-query >/dev/null 2>&1; then \
	         dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; fi;; \
	  esac; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "jamfe: installing missing Debian packages:$$missing"; \
	    (apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q $$missing) >/tmp/jamfe-apt.log 2>&1 \
	      || { tail -20 /tmp/jamfe-apt.log; echo "jamfe: apt-get failed (log: /tmp/jamfe-apt.log)"; exit 1; }; \
	  else \
	    echo "jamfe: missing packages:$$missing"; \
	    echo "install them with:  sudo apt-get install -y$$missing"; exit 1; \
	  fi; \
	fi
endef

deps-build:   ; $(call need_pkgs,$(PKG_BUILD))
deps-test:    ; $(call need_pkgs,$(PKG_TEST))
deps-check:   ; $(call need_pkgs,$(PKG_CHECK))
deps-figures: ; $(call need_pkgs,$(PKG_FIGURES))

# ---------------------------------------------------------------- builds
$(BUILD)/%/.dir:
	@mkdir -p $(dir $@) && touch $@

$(BUILD)/gcc/%: examples/%.c $(HDR) | $(BUILD)/gcc/.dir
	gcc $(CSTD) $(OPT) -I. $< -o $@ $(LIBS)

# the command-line program (cli/: jamfe.c and its deck reader and writer)
$(BUILD)/jamfe: cli/jamfe.c $(INP_HDR) $(HDR) | $(BUILD)/gcc/.dir
	gcc $(CSTD) $(OPT) $(SPARSE) -I. $< -o $@ $(SPARSE_LIBS) $(LIBS)

# the comparison tool of docs/validating.md (libc and libm only)
$(BUILD)/jamfe-compare: tools/jamfe_compare.c | $(BUILD)/gcc/.dir
	gcc $(CSTD) $(OPT) $< -o $@ -lm

$(BUILD)/gcc/test_jamfe: $(TEST_SRC) tests/harness.h tests/impl.c $(INP_HDR) $(HDR) | $(BUILD)/gcc/.dir
	gcc $(CSTD) $(OPT) -I. -Itests tests/impl.c $(TEST_SRC) -o $@ $(GSL) $(LIBS)

$(BUILD)/clang/test_jamfe: $(TEST_SRC) tests/harness.h tests/impl.c $(INP_HDR) $(HDR) | $(BUILD)/clang/.dir
	clang $(CSTD) $(OPT) $(SPARSE) -I. -Itests tests/impl.c $(TEST_SRC) -o $@ $(GSL) $(SPARSE_LIBS) $(LIBS)

# Both compilers build and run the suite (clang with the sparse backend when
# UMFPACK=1, gcc with LAPACK only); the totals are summed.
test: deps-test $(BUILD)/jamfe $(BUILD)/jamfe-compare $(addprefix $(BUILD)/gcc/,$(EXAMPLES)) $(BUILD)/gcc/test_jamfe $(BUILD)/clang/test_jamfe
	@pass=0; fail=0; \
	for cc in gcc clang; do \
	  echo "== tests built with $$cc"; \
	  $(RUNENV) JAMFE_CLI=$(BUILD)/jamfe JAMFE_EXAMPLES=$(BUILD)/gcc JAMFE_TMPDIR=$(BUILD)/$$cc ./$(BUILD)/$$cc/test_jamfe $(TESTARGS) | tee $(BUILD)/$$cc/test.log; \
	  line=$$(grep -E '^[0-9]+ passed, [0-9]+ failed' $(BUILD)/$$cc/test.log | tail -1); \
	  if [ -z "$$line" ]; then echo "test binary ($$cc) crashed"; fail=$$((fail+1)); continue; fi; \
	  pass=$$((pass + $$(echo $$line | cut -d' ' -f1))); \
	  fail=$$((fail + $$(echo $$line | cut -d' ' -f3))); \
	done; \
	echo "== jamfe-compare (tests/test_compare.sh)"; \
	JAMFE_COMPARE=$(BUILD)/jamfe-compare JAMFE_CLI=$(BUILD)/jamfe JAMFE_TMPDIR=$(BUILD) sh tests/test_compare.sh | tee $(BUILD)/test_compare.log; \
	line=$$(grep -E '^[0-9]+ passed, [0-9]+ failed' $(BUILD)/test_compare.log | tail -1); \
	if [ -z "$$line" ]; then echo "tests/test_compare.sh did not finish"; fail=$$((fail+1)); else \
	  pass=$$((pass + $$(echo $$line | cut -d' ' -f1))); fail=$$((fail + $$(echo $$line | cut -d' ' -f3))); fi; \
	echo "$$pass passed, $$fail failed"; [ $$fail -eq 0 ]

valgrind: deps-check build/jamfe build/gcc/test_jamfe
	mkdir -p build/valgrind && JAMFE_CLI=build/jamfe JAMFE_TMPDIR=build/valgrind OPENBLAS_NUM_THREADS=1 valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
	  ./build/gcc/test_jamfe --quick

# ---------------------------------------------------------------- verify, bench
build/gcc/verify_%: verify/%.c $(HDR) | build/gcc/.dir
	gcc $(CSTD) -O2 -g $(SPARSE) -I. $< -o $@ $(GSL) $(SPARSE_LIBS) $(LIBS)

VERIFY = $(patsubst verify/%.c,build/gcc/verify_%,$(wildcard verify/*.c))
verify: deps-test $(VERIFY)
	@st=0; for v in $(VERIFY); do ./$$v || st=1; done; exit $$st

build/gcc/bench_%: bench/%.c $(HDR) | build/gcc/.dir
	gcc $(CSTD) -O3 -march=native -g -I. $< -o $@ $(LIBS)

# bench_rve_umfpack: bench/rve.c with the sparse backend, beside the LAPACK one
build/gcc/bench_rve_umfpack: bench/rve.c $(HDR) | build/gcc/.dir
	gcc $(CSTD) -O3 -march=native -g $(SPARSE) -I. $< -o $@ $(SPARSE_LIBS) $(LIBS)

BENCH = $(patsubst bench/%.c,build/gcc/bench_%,$(wildcard bench/*.c)) $(if $(SPARSE),build/gcc/bench_rve_umfpack)
bench: deps-build $(BENCH)
	@for b in $(BENCH); do ./$$b || exit 1; done

# The convergence matrix of issue 17 (bench/matrix.py explains it; hours on
# two cores, not part of `make test`): writes bench/matrix.md and .csv.
#   JOBS=n         runs at once (default 1)
#   TIMEOUT=s      seconds per run before it is killed (row "timeout"; 900)
#   QUICK=1        mesh 2, penalty only (a smoke test; build/matrix-quick.md)
#   ONLY=regex     the runs whose key geometry:R:mode:strain:friction:mesh
#                  matches, e.g. ONLY=staggered, ONLY=':0.5:xy:', ONLY=':8$$'
#   MATRIX_OUT=b   write b.md, b.csv instead
#   CLI_ARGS='..'  more CLI options for every run (e.g. '--line-search on')
#   COMMIT=rev     build the CLI from `git archive rev` (in build/matrix-work/)
#                  instead of using $(BUILD)/jamfe: the committed sources only
#   DETERMINISM=1  the mesh 4 runs against --newton full, --threads 2, direct
#                  (no restart) and the LAPACK-only build (build/lapack/jamfe):
#                  bench/matrix-determinism.md
# Share the machine: `nice -n 15 make matrix`.
JOBS    ?= 1
TIMEOUT ?= 900
MATRIX_ARGS = --jamfe $(BUILD)/jamfe --jobs $(JOBS) --timeout $(TIMEOUT) $(if $(filter 1,$(QUICK)),--quick) \
              $(if $(ONLY),--only '$(ONLY)') $(if $(MATRIX_OUT),--out $(MATRIX_OUT)) \
              $(if $(filter 1,$(DETERMINISM)),--determinism --lapack build/lapack/jamfe) $(if $(COMMIT),--commit $(COMMIT)) \
              $(if $(CLI_ARGS),--cli-args '$(CLI_ARGS)')
matrix: deps-build $(if $(COMMIT),,$(BUILD)/jamfe $(if $(filter 1,$(DETERMINISM)),matrix-lapack))
	python3 bench/matrix.py $(MATRIX_ARGS) --command 'make matrix'

# the CLI without UMFPACK, beside build/jamfe (for DETERMINISM=1)
matrix-lapack:
	$(MAKE) UMFPACK=0 BUILD=build/lapack build/lapack/jamfe

# The paper's figures (figures/README.md is the gallery); `make -j2 figures`
# runs independent geometries in parallel.
# FIGS=fig2ab (or fig2c fig2d fig4 fig6): only those panels (fig2ab: about
# a minute, the quickest first plot).
figures: deps-figures build/jamfe
	$(MAKE) -C figures $(FIGS) JAMFE=$(CURDIR)/build/jamfe

# ---------------------------------------------------------------- interop, checks
crosscheck: deps-build
	sh crosscheck/run.sh
	sh crosscheck/reference.sh

# Static analysis of the implementation (the header compiled with
# JAMFE_IMPLEMENTATION). Chosen warnings, all errors: cppcheck's warning,
# performance and portability classes; clang-tidy's clang-analyzer-* and
# bugprone-*, without bugprone-easily-swappable-parameters (the API takes
# (node, comp) and (i, j) pairs by design), bugprone-narrowing-conversions
# and bugprone-implicit-widening-of-multiplication-result (int indices into
# arrays sized with size_t casts where it matters), and the C11 Annex K
# "use memcpy_s" advice (not C99).
TIDY_CHECKS = -*,clang-analyzer-*,bugprone-*,-bugprone-easily-swappable-parameters,-bugprone-narrowing-conversions,-bugprone-implicit-widening-of-multiplication-result,-clang-analyzer-security.insecureAPI.DeprecatedOrUnsafeBufferHandling
lint: | build/gcc/.dir
	@printf '#define JAMFE_IMPLEMENTATION\n#include "jamfe.h"\n' > build/gcc/lint.c
	cppcheck --std=c99 --enable=warning,performance,portability --error-exitcode=1 --inline-suppr --quiet -I. build/gcc/lint.c
	clang-tidy build/gcc/lint.c -header-filter='jamfe\.h' --checks='$(TIDY_CHECKS)' --warnings-as-errors='*' --quiet -- -std=c99 -I$(CURDIR)
	clang-tidy build/gcc/lint.c -header-filter='jamfe\.h' --checks='$(TIDY_CHECKS)' --warnings-as-errors='*' --quiet -- -std=c99 -DJAMFE_UMFPACK -I$(CURDIR)

# Three libFuzzer targets, FUZZ_SECONDS each: the restart reader, the .inp
# deck reader of --mesh-file and the CLI option parser, each seeded with real
# inputs (a state file, an exported deck, argument lists).
FUZZ_SECONDS ?= 60
FUZZCC = clang -std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -I.
fuzz: build/jamfe | build/gcc/.dir
	mkdir -p build/fuzz/restart.corpus build/fuzz/inp.corpus build/fuzz/cli.corpus
	$(FUZZCC) tests/fuzz/restart.c -o build/fuzz/restart $(LIBS)
	$(FUZZCC) tests/fuzz/inp.c -o build/fuzz/inp $(LIBS)
	$(FUZZCC) tests/fuzz/cli.c -o build/fuzz/cli $(LIBS)
	build/jamfe --geometry layers --mesh 1 --mode xy --points 1 --quiet --out build/fuzz/seed
	cp build/fuzz/seed/stepC.state build/fuzz/restart.corpus/seed.state
	build/jamfe --geometry square --R 0.5 --mesh 2 --mode xx --quiet --export-inp build/fuzz/inp.corpus/square.inp
	cp tests/fuzz/two_cubes.inp build/fuzz/inp.corpus/
	printf -- '--geometry\nsquare\n--R\n0.5\n--mode\nxy\nzz\n--points\n4' > build/fuzz/cli.corpus/a
	printf -- '--mesh-file\nc.inp\n--lattice\n1,1,1\n--gap\n0,1e-3,0\n--fibre\n0,0,0' > build/fuzz/cli.corpus/b
	printf -- '--geometry\nlayers\n--E\n2e9\n--nu\n0.42\n--mu\n0.3\n--strain\n-0.01' > build/fuzz/cli.corpus/c
	cd build/fuzz && OPENBLAS_NUM_THREADS=1 ./restart -max_total_time=$(FUZZ_SECONDS) restart.corpus
	cd build/fuzz && ./inp -max_total_time=$(FUZZ_SECONDS) -max_len=8192 inp.corpus
	cd build/fuzz && ./cli -max_total_time=$(FUZZ_SECONDS) -close_fd_mask=3 cli.corpus

check: deps-check
	$(MAKE) test SAN=1
	$(MAKE) valgrind
	$(MAKE) lint

# ---------------------------------------------------------------- install
install:
	install -d $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/share/doc/jamfe
	install -m 644 jamfe.h $(DESTDIR)$(PREFIX)/include/jamfe.h
	install -m 644 LICENSE $(DESTDIR)$(PREFIX)/share/doc/jamfe/LICENSE
	sed -e 's|@PREFIX@|$(PREFIX)|' -e "s|@VERSION@|$$(sed -n 's/^#define JAMFE_VERSION_STRING "\(.*\)"/\1/p' jamfe.h)|" \
	  jamfe.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/jamfe.pc

uninstall:
	rm -f $(DESTDIR)$(PREFIX)/include/jamfe.h $(DESTDIR)$(PREFIX)/lib/pkgconfig/jamfe.pc
	rm -rf $(DESTDIR)$(PREFIX)/share/doc/jamfe

clean:
	rm -rf build

# the reference dataset (reference/README.md; hours for all cases: not make test)
include reference/reference.mk
