{%- include "header.v" %}
//
// Interface: one result per clock. `ce` low freezes the whole pipeline; `rst` (synchronous,
// active high) clears every valid; a data register loads only when its valid input is high.
// Bits that rounding drops are routed into wires named *_unused_* (kept for lint, removed by
// synthesis); *_unused_hi bits are zero for every legal input (range analysis).

`default_nettype none

module {{ top }} (
{%- for port in ports %}
    {{ port }}{% if !loop.last %},{% endif %}
{%- endfor %}
);
{%- for c in constants %}

    {{ c }}
{%- endfor %}
{% for st in stages %}
    // ---------------------------------------------------------------------------------
    // stage {{ st.index }}: {{ st.computes }}{% if !st.formats.is_empty() %}  ({{ st.formats }}){% endif %}
    // ---------------------------------------------------------------------------------
{%- for line in st.ops %}
{%- match line.line %}
{%- when Line::Assign { dst, expr } %}
    wire {{ dst.range() }}{{ dst.name }} = {{ expr }}; // {{ line.comment }}
{%- when Line::Split { pieces, src } %}
    // {{ line.comment }}
{%- for piece in pieces %}
    wire {{ piece.range() }}{{ piece.name }};
{%- endfor %}
    assign { {%- for piece in pieces %}{{ piece.name }}{% if !loop.last %}, {% endif %}{% endfor -%} } = {{ src }};
{%- when Line::Instance { module, instance, in_port, input, out_port, output } %}
    wire {{ output.range() }}{{ output.name }};
    {{ module }} {{ instance }} (.{{ in_port }}({{ input }}), .{{ out_port }}({{ output.name }})); // {{ line.comment }}
{%- endmatch %}
{%- endfor %}

    reg {{ st.valid }};
{%- for reg in st.regs %}
    reg {{ reg.net.range() }}{{ reg.net.name }};{% if reg.carried %} // carried{% endif %}
{%- endfor %}

    always @(posedge clk) begin
        if (rst) begin
            {{ st.valid }} <= 1'b0;
        end else if (ce) begin
            {{ st.valid }} <= {{ st.valid_in }};
        end
    end

    always @(posedge clk) begin
        if (ce && {{ st.valid_in }}) begin
{%- for reg in st.regs %}
            {{ reg.net.name }} <= {{ reg.next }};
{%- endfor %}
        end
    end
{% endfor %}
    assign out_valid = {{ out_valid_reg }};
    assign out = {{ out_reg }};

endmodule

`default_nettype wire
