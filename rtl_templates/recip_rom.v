{%- include "header.v" %}
//
{%- for line in description %}
// {{ line }}
{%- endfor %}

`default_nettype none

module {{ module }} (
    input  wire {{ index_range }}index,
    output reg  {{ out_range }}{{ port }}
);
    always @* begin
        case (index)
{%- for (index, value, comment) in entries %}
            {{ index }}: {{ port }} = {{ value }}; // {{ comment }}
{%- endfor %}
        endcase
    end
endmodule

`default_nettype wire
