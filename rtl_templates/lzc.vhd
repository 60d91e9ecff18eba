{%- include "header.vhd" %}
--
-- Leading-zero count of {{ what }}

library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity {{ module }} is
    port (
        x : in {{ in_type }};
        count : out {{ out_type }}
    );
end entity {{ module }};

architecture rtl of {{ module }} is
begin
    count <=
{%- for (value, bit) in rows %}
        {{ value }} when x({{ bit }}) = '1' else
{%- endfor %}
        {{ default }};
end architecture rtl;
