{%- include "header.vhd" %}
--
-- Interface: one result per clock. `ce` low freezes the whole pipeline; `rst` (synchronous,
-- active high) clears every valid; a data register loads only when its valid input is high.
-- Bits that rounding drops go to signals named *_unused_* (removed by synthesis);
-- *_unused_hi bits are zero for every legal input (range analysis). Names are the Verilog's,
-- but the output port: VHDL reserves `out`, so it is `{{ out_port }}`.

library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity {{ top }} is
    port (
{%- for port in ports %}
        {{ port }}{% if !loop.last %};{% endif %}
{%- endfor %}
    );
end entity {{ top }};

architecture rtl of {{ top }} is
{%- for c in constants %}
    constant {{ c.0 }} : {{ c.1 }} := {{ c.2 }}; -- {{ c.3 }}
{%- endfor %}
{%- for st in stages %}

    -- stage {{ st.index }}
{%- for s in st.signals %}
    signal {{ s.0 }} : {{ s.1 }};{% if !s.2.is_empty() %} -- {{ s.2 }}{% endif %}
{%- endfor %}
    signal {{ st.valid }} : std_logic;
{%- endfor %}
begin
{%- for st in stages %}

    -- ---------------------------------------------------------------------------------
    -- stage {{ st.index }}: {{ st.computes }}{% if !st.formats.is_empty() %}  ({{ st.formats }}){% endif %}
    -- ---------------------------------------------------------------------------------
{%- for s in st.stmts %}
{%- if !s.before.is_empty() %}
    -- {{ s.before }}
{%- endif %}
    {{ s.text }}
{%- endfor %}

    process (clk)
    begin
        if rising_edge(clk) then
            if rst = '1' then
                {{ st.valid }} <= '0';
            elsif ce = '1' then
                {{ st.valid }} <= {{ st.valid_in }};
            end if;
        end if;
    end process;

    process (clk)
    begin
        if rising_edge(clk) then
            if ce = '1' and {{ st.valid_in }} = '1' then
{%- for r in st.regs %}
                {{ r.0 }} <= {{ r.1 }};
{%- endfor %}
            end if;
        end if;
    end process;
{%- endfor %}

    out_valid <= {{ out_valid_reg }};
    {{ out_port }} <= {{ out_reg }};
{%- if !probes.is_empty() %}

    -- Co-simulation probes: every stage register on a port (GHDL 2.0 has no external names).
{%- for p in probes %}
    {{ p.0 }} <= {{ p.1 }};
{%- endfor %}
{%- endif %}
end architecture rtl;
