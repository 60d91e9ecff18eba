{#- The rounding both float divides end with (the pipelined one's last stage, the naive one's
    only): eo_last names their exponent, rem_last and rem_width their remainder. #}
    wire sub = {{ eo_last }} <= {{ ew }}'d{{ offset }};
{%- if subnormals %}
    // Below the smallest normal: field 0 and the significand shifted right.
    wire [{{ ew - 1 }}:0] sh_raw = {{ ew }}'d{{ offset + 1 }} - {{ eo_last }};
    wire [{{ shw - 1 }}:0] sh = !sub ? {{ shw }}'d0 : (sh_raw >= {{ ew }}'d{{ p + 2 }}) ? {{ shw }}'d{{ p + 2 }} : sh_raw[{{ shw - 1 }}:0];
    wire [{{ p + 1 }}:0] sig_sh = sig >> sh;
    wire lost = (sig_sh << sh) != sig;
    wire [{{ ew - 1 }}:0] field = sub ? {{ ew }}'d0 : {{ eo_last }} - {{ ew }}'d{{ offset + 1 }};
{%- else %}
    // No legal input falls below the smallest normal: flushed to zero if one did.
    wire [{{ p + 1 }}:0] sig_sh = sig;
    wire lost = 1'b0;
    wire [{{ ew - 1 }}:0] field = {{ eo_last }} - {{ ew }}'d{{ offset + 1 }};
{%- endif %}
    wire sticky = ({{ rem_last }} != {{ rem_width }}'d0) | lost;
    wire [{{ pw - 1 }}:0] pre = {1'b0, field, {{ p }}'d0} + { {{- pw - p - 1 }}'d0, sig_sh[{{ p + 1 }}:1]};
    wire inc = sig_sh[0] & (pre[0] | sticky);
    wire [{{ pw - 1 }}:0] word = pre + { {{- pw - 1 }}'d0, inc};
    wire ovf = word > {{ pw }}'d{{ max_code }};