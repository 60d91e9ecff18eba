{%- include "header.vhd" %}
--
-- Reciprocal seed ROM: y0 ({{ entry_format }}) indexed by the top fraction bits of m. Each entry is
-- the code nearest 2/(lo + hi) of its interval of m (datapath::reciprocal_table).

library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity {{ module }} is
    port (
        index : in {{ index_type }};
        y0 : out {{ out_type }}
    );
end entity {{ module }};

architecture rtl of {{ module }} is
    type table_t is array (0 to {{ last }}) of {{ out_type }};
    constant TABLE : table_t := (
{%- for (index, value, comment) in entries %}
        {{ index }} => {{ value }}{% if loop.index0 < last %},{% else %} {% endif %} -- {{ comment }}
{%- endfor %}
    );
begin
    y0 <= TABLE(to_integer(index));
end architecture rtl;
