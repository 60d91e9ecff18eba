{%- include "header.v" %}
//
// AXI4-Stream wrapper of {{ core }} (the pipeline, one result per clock).
//   s_axis_tdata[{{ s_width - 1 }}:0]: {% for f in fields %}{{ f.0 }} = [{{ f.2 + f.1 - 1 }}:{{ f.2 }}]{% if !loop.last %}, {% endif %}{% endfor %}{% if s_pad > 0 %}, the rest zero-padding{% endif %}
//   m_axis_tdata[{{ m_width - 1 }}:0]: out = [{{ out_width - 1 }}:0]{% if m_pad > 0 %}, the rest zero{% endif %}
// Backpressure: the pipeline's clock enable is low only while its last stage holds a result
// and the two-entry skid buffer is full; s_axis_tready is that enable, a function of registers
// only (no combinational path from m_axis_tready to s_axis_tready). A result leaves the
// pipeline only into a free skid entry, so none is lost or duplicated. `rst` is synchronous,
// active high.

`default_nettype none

module {{ top }} (
{%- for port in ports %}
    {{ port }}{% if !loop.last %},{% endif %}
{%- endfor %}
);
    wire core_valid;
    wire [{{ out_width - 1 }}:0] core_out;
    reg  [1:0] skid_count;
    reg  [{{ out_width - 1 }}:0] skid0;  // the head, presented on m_axis_tdata
    reg  [{{ out_width - 1 }}:0] skid1;
    wire ce = !core_valid || (skid_count != 2'd2);
    wire push = ce && core_valid;
    wire pop = m_axis_tready && (skid_count != 2'd0);
{%- if s_pad > 0 %}
    wire unused_tdata_pad = ^s_axis_tdata[{{ s_width - 1 }}:{{ s_width - s_pad }}];
{%- endif %}

    {{ core }} core (
        .clk(clk), .rst(rst), .ce(ce), .in_valid(s_axis_tvalid),
{%- for f in fields %}
        .{{ f.0 }}(s_axis_tdata[{{ f.2 + f.1 - 1 }}:{{ f.2 }}]),
{%- endfor %}
        .out_valid(core_valid), .out(core_out)
    );

    always @(posedge clk) begin
        if (rst) begin
            skid_count <= 2'd0;
        end else begin
            case ({push, pop})
                2'b10: skid_count <= skid_count + 2'd1;
                2'b01: skid_count <= skid_count - 2'd1;
                default: ;
            endcase
        end
    end

    always @(posedge clk) begin
        case ({push, pop})
            2'b10: begin
                if (skid_count == 2'd0) skid0 <= core_out;
                else skid1 <= core_out;
            end
            2'b01: skid0 <= skid1;
            2'b11: begin
                if (skid_count == 2'd1) begin
                    skid0 <= core_out;
                end else begin
                    skid0 <= skid1;
                    skid1 <= core_out;
                end
            end
            default: ;
        endcase
    end

    assign s_axis_tready = ce;
    assign m_axis_tvalid = skid_count != 2'd0;
    assign m_axis_tdata = {% if m_pad > 0 %}{ {{ m_pad }}'d0, skid0 }{% else %}skid0{% endif %};

endmodule

`default_nettype wire
