# cocotb's makefile for {{ test }}.py on {{ top }} (called by `make cocotb`).
SIM ?= icarus
TOPLEVEL_LANG ?= verilog
VERILOG_SOURCES := {% for f in sources %}$(CURDIR)/{{ f }}{% if !loop.last %} {% endif %}{% endfor %}
COCOTB_TOPLEVEL := {{ top }}
COCOTB_TEST_MODULES := {{ test }}
COCOTB_CONFIG ?= cocotb-config
include $(shell $(COCOTB_CONFIG) --makefiles)/Makefile.sim
