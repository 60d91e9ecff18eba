{%- include "header.v" %}
//
// Reciprocal seed ROM: y0 ({{ entry_format }}) indexed by the top fraction bits of m. Each entry is
// the code nearest 2/(lo + hi) of its interval of m (datapath::reciprocal_table).

`default_nettype none

module {{ module }} (
    input  wire {{ index_range }}index,
    output reg  {{ out_range }}y0
);
    always @* begin
        case (index)
{%- for (index, value, comment) in entries %}
            {{ index }}: y0 = {{ value }}; // {{ comment }}
{%- endfor %}
        endcase
    end
endmodule

`default_nettype wire
