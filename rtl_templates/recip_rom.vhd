{%- include "header.vhd" %}
--
{%- for line in description %}
-- {{ line }}
{%- endfor %}

library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity {{ module }} is
    port (
        index : in {{ index_type }};
        {{ port }} : out {{ out_type }}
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
    {{ port }} <= TABLE(to_integer(index));
end architecture rtl;
