# cocotb's makefile for {{ test }}.py on {{ top }} (VHDL-2008 on GHDL; called by `make cocotb`).
SIM ?= ghdl
TOPLEVEL_LANG ?= vhdl
VHDL_SOURCES := {% for f in sources %}$(CURDIR)/{{ f }}{% if !loop.last %} {% endif %}{% endfor %}
COCOTB_TOPLEVEL := {{ top }}
COCOTB_TEST_MODULES := {{ test }}
GHDL_ARGS += --std=08
# Registers hold 'U' until their first load: numeric_std's metavalue warnings are noise.
SIM_ARGS += --ieee-asserts=disable
COCOTB_CONFIG ?= cocotb-config
include $(shell $(COCOTB_CONFIG) --makefiles)/Makefile.sim
