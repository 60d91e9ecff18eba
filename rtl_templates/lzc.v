{%- include "header.v" %}
//
// Leading-zero count of d's integer part ({{ in_width }} bits). d >= 1 for every legal input, so
// the all-zero input (default row) never occurs; it maps to the largest count.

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
