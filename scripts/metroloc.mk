# metroloc stage reruns with Make.
#
#   make -f scripts/metroloc.mk RUN=runs/x all            # every stage that is stale
#   make -f scripts/metroloc.mk RUN=runs/x export         # export and what it needs
#   make -f scripts/metroloc.mk RUN=runs/x SET="export.voxel_leaf_m=0.05" all
#   make -f scripts/metroloc.mk RUN=runs/x -n all         # what would run, runs nothing
#
# A stage reruns exactly when one of its inputs or its own effective config changed:
# - its inputs are the manifests of the stages it reads (a rerun upstream rewrites them) and, for
#   ingest, the files of input/ (and for evaluate, truth/);
# - its effective config is RUN/effective-config/<stage>.yaml, which metroloc-config rewrites at
#   the start of every make call, but only when its content changed.
# Touching nothing reruns nothing. A failed stage leaves its previous manifest (or none), so the next
# call retries it. Config comes from RUN/config.yaml (if present), CONFIG (files) and SET (key=value).
#
# Variables: RUN (required), BIN (folder of the metroloc-* executables), CONFIG, SET,
#            STAGE_FLAGS (extra flags for every stage, e.g. --threads 2 --quiet).

ifndef RUN
$(error RUN=<run folder> is required, e.g. make -f scripts/metroloc.mk RUN=runs/demo all)
endif

MK_DIR := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
BIN ?= $(abspath $(MK_DIR)/../build/bin)
CONFIG ?=
SET ?=
STAGE_FLAGS ?=
STAGES := ingest odometry refine export evaluate report

CFG_ARGS := $(foreach f,$(CONFIG),--config $(f)) $(foreach s,$(SET),--set $(s))
STAGE_CMD = $(BIN)/metroloc-$(1) --run $(RUN) $(CFG_ARGS) $(STAGE_FLAGS)

.SUFFIXES:
.PHONY: all help status $(STAGES)

# Refresh the effective configs before any rule is considered (not for 'help').
ifneq ($(MAKECMDGOALS),help)
CFG_STATUS := $(shell $(BIN)/metroloc-config --run $(RUN) --all --quiet $(CFG_ARGS) 1>&2; echo $$?)
ifneq ($(CFG_STATUS),0)
$(error metroloc-config failed (exit $(CFG_STATUS)); see the error above)
endif
endif

all: report

help:
	@sed -n '2,20p' $(lastword $(MAKEFILE_LIST))

# The dependency graph of the stages: one place, used by make and by scripts/nightly.sh.
M = $(RUN)/$(1)/manifest.json
C = $(RUN)/effective-config/$(1).yaml
INPUT_FILES := $(wildcard $(RUN)/input/*)
TRUTH_FILES := $(wildcard $(RUN)/truth/*)

$(call M,ingest): $(call C,ingest) $(INPUT_FILES) | $(RUN)/input
	$(call STAGE_CMD,ingest)
$(call M,odometry): $(call C,odometry) $(call M,ingest)
	$(call STAGE_CMD,odometry)
$(call M,refine): $(call C,refine) $(call M,odometry) $(call M,ingest)
	$(call STAGE_CMD,refine)
$(call M,export): $(call C,export) $(call M,refine) $(call M,ingest)
	$(call STAGE_CMD,export)
$(call M,evaluate): $(call C,evaluate) $(call M,odometry) $(call M,refine) $(call M,export) $(TRUTH_FILES)
	$(call STAGE_CMD,evaluate)
$(call M,report): $(call C,report) $(call M,evaluate) $(call M,ingest) $(call M,refine) $(call M,export)
	$(call STAGE_CMD,report)

$(STAGES): %: $(RUN)/%/manifest.json

$(RUN)/input:
	@echo "metroloc.mk: $(RUN)/input/ does not exist (no recording in this run folder)" >&2; exit 3

# What is stale, without running anything.
status:
	@for s in $(STAGES); do \
	  if $(MAKE) --no-print-directory -q -f $(lastword $(MAKEFILE_LIST)) RUN=$(RUN) BIN=$(BIN) \
	       CONFIG="$(CONFIG)" SET="$(SET)" $(RUN)/$$s/manifest.json 2>/dev/null; \
	  then echo "$$s: up to date"; else echo "$$s: stale"; fi; done
