// Icarus Verilog co-simulation testbench of schlick-rtl, generated for configuration
// {{ hash }} ({{ options }}) -- do not edit.
//
// The second, independent simulator: the same vectors file, streamed at one per clock with
// random bubbles (in_valid low) and clock-enable stalls (ce low); every stage register of the
// design is compared (by hierarchical reference) at the cycle its vector sits in it, with the
// valid beside it, and the output port at the latency. Stops at the first mismatch. Prints
// `N passed, M failed`, then ends with $fatal (a non-zero exit status) when M > 0.
`timescale 1ns/1ps
`default_nettype none

module cosim_tb;
    localparam integer COUNT = {{ count }};
    localparam integer LAT = {{ latency }};
    localparam [31:0] BUBBLE_THR = 32'd{{ bubble_thr }};
    localparam [31:0] STALL_THR = 32'd{{ stall_thr }};

    reg clk, rst, ce, in_valid;
{%- for d in drives %}
    reg [{{ d.1 - 1 }}:0] {{ d.0 }};
{%- endfor %}
    wire out_valid;
    wire [{{ out_width - 1 }}:0] out;

    {{ top }} dut (
        .clk(clk), .rst(rst), .ce(ce), .in_valid(in_valid),
{%- for d in drives %}
        .{{ d.0 }}({{ d.0 }}),
{%- endfor %}
        .out_valid(out_valid), .out(out)
    );

{%- for c in columns %}
    reg [{{ c.width - 1 }}:0] v_{{ c.name }} [0:COUNT-1];
{%- endfor %}

    localparam KEEP_GOING = {% if keep_going %}1{% else %}0{% endif %};
    integer slot [0:LAT-1];
    reg bad [0:LAT-1];
    integer fo;
    integer fd, r, i, k, next, done, passed, failed, cycle, drive, stop, want;
    reg got;
    reg [31:0] rng;
    reg [8*8192:1] header;

    task tick;
        begin
            #1 clk = 1'b1;
            #1 clk = 1'b0;
            cycle = cycle + 1;
        end
    endtask

    task next_rand;
        begin
            rng = rng ^ (rng << 13);
            rng = rng ^ (rng >> 17);
            rng = rng ^ (rng << 5);
        end
    endtask

    task drive_inputs(input integer j);
        begin
{%- for d in drives %}
            {{ d.0 }} = v_{{ d.2 }}[j];
{%- endfor %}
        end
    endtask

    task show_inputs(input integer j);
        begin
            $display("  inputs: c=0x%0h n=0x%0h coef=0x%0h", v_c[j], v_n[j], v_coef[j]);
        end
    endtask

    // Compares stage kk against vector j; sets stop on a mismatch.
    task check_stage(input integer kk, input integer j);
        begin
            case (kk)
{%- for s in stages %}
            {{ loop.index0 }}: begin
                got = dut.{{ s.name }}_valid;
                if (got !== (j >= 0)) begin
                    $display("MISMATCH at cycle %0d: stage {{ s.index }} ({{ s.name }}) valid is %0d, expected %0d", cycle, got, j >= 0);
                    if (j >= 0) show_inputs(j);
                    stop = 1;
                end
{%- for r in s.regs %}
                else if (j >= 0 && dut.{{ r.0 }} !== v_{{ r.2 }}[j]) begin
                    $display("MISMATCH at vector %0d (cycle %0d): first differing stage {{ s.index }} of %0d, {{ s.name }}", j, cycle, LAT);
                    show_inputs(j);
                    $display("  {{ r.0 }} ({{ r.1 }}): expected 0x%0h actual 0x%0h", v_{{ r.2 }}[j], dut.{{ r.0 }});
                    stop = 1;
                end
{%- endfor %}
            end
{%- endfor %}
            default: ;
            endcase
        end
    endtask

{%- if !trace.is_empty() %}
    initial begin
        $dumpfile("{{ trace }}");
        $dumpvars(0, cosim_tb);
    end
{%- endif %}

    initial begin
        fd = $fopen("{{ vectors }}", "r");
        if (fd == 0) begin
            $display("error: cannot open {{ vectors }}");
            $display("0 passed, 0 failed");
            $fatal(1, "cannot open {{ vectors }}");
        end else begin
            r = $fgets(header, fd);
            for (i = 0; i < COUNT; i = i + 1) begin
                r = $fscanf(fd, "{{ scan_format }}\n"{% for c in columns %}, v_{{ c.name }}[i]{% endfor %});
            end
            $fclose(fd);
            $display("loaded %0d vectors for configuration {{ hash }}", COUNT);
            $fflush;
            rng = 32'd{{ seed }};
            cycle = 0; stop = 0; passed = 0; failed = 0; next = 0; done = 0;
            for (k = 0; k < LAT; k = k + 1) begin
                slot[k] = -1;
                bad[k] = 1'b0;
            end
            fo = 0;
{%- if !outputs.is_empty() %}
            fo = $fopen("{{ outputs }}", "w");
{%- endif %}
            clk = 1'b0; rst = 1'b1; ce = 1'b1; in_valid = 1'b1;
            drive_inputs(0);
            tick;
            tick;
            rst = 1'b0;
            for (k = 0; k < LAT; k = k + 1) check_stage(k, -1);
            while (done < COUNT && stop == 0) begin
                next_rand;
                ce = rng >= STALL_THR;
                next_rand;
                in_valid = (next < COUNT) && (rng >= BUBBLE_THR);
                next_rand;
                drive = in_valid ? next : (rng % COUNT);
                drive_inputs(drive);
                tick;
                if (ce) begin
                    for (k = LAT - 1; k > 0; k = k - 1) begin
                        slot[k] = slot[k - 1];
                        bad[k] = bad[k - 1];
                    end
                    slot[0] = in_valid ? next : -1;
                    bad[0] = 1'b0;
                    if (in_valid) next = next + 1;
                end
                for (k = 0; k < LAT && stop == 0; k = k + 1) begin
                    check_stage(k, slot[k]);
                    if (stop != 0 && KEEP_GOING) begin
                        if (slot[k] >= 0) bad[k] = 1'b1;
                        stop = 0;
                    end
                end
                if (stop == 0 && (out_valid !== (slot[LAT-1] >= 0) || (slot[LAT-1] >= 0 && out !== v_{{ out_name }}[slot[LAT-1]]))) begin
                    $display("MISMATCH at cycle %0d: output port differs from the last stage", cycle);
                    if (KEEP_GOING) bad[LAT-1] = 1'b1; else stop = 1;
                end
                if (stop != 0) begin
                    failed = failed + 1;
                end else if (ce && slot[LAT-1] >= 0) begin
                    if (fo != 0) $fdisplay(fo, "%0h", out);
                    if (bad[LAT-1]) failed = failed + 1; else passed = passed + 1;
                    done = done + 1;
                end
            end
            if (stop != 0 && done + failed < COUNT) $display("stopped at the first mismatch: %0d vectors not run", COUNT - done - failed);
            $display("stats vectors=%0d cycles=%0d", passed + failed, cycle);
            if (fo != 0) $fclose(fo);
            $display("%0d passed, %0d failed", passed, failed);
            $fflush;
            // The exit status counts: non-zero on any mismatch.
            if (failed != 0) $fatal(1, "%0d vectors failed", failed);
        end
    end
endmodule

`default_nettype wire
