{%- include "header.v" %}
//
// Leading-zero count of {{ what }}

`default_nettype none

module {{ module }} (
    input  wire {{ in_range }}x,
    output reg  {{ out_range }}count
);
    always @* begin
        casez (x)
{%- for (pattern, value) in rows %}
            {{ pattern }}: count = {{ value }};
{%- endfor %}
            default: count = {{ default }};
        endcase
    end
endmodule

`default_nettype wire
