-- GHDL co-simulation testbench of schlick-rtl, generated for configuration
-- {{ hash }} ({{ options }}) -- do not edit.
--
-- The VHDL design against the model's vectors file, as the Verilator and Icarus testbenches
-- do: one vector per clock with random bubbles (in_valid low) and clock-enable stalls (ce
-- low); every stage register (on the design's probe_* ports) is compared at the cycle its
-- vector sits in it, with the valid beside it, and the output port at the latency. The file is
-- read with textio as the vectors enter (at most LAT + 1 in flight). Stops at the first
-- mismatch unless KEEP_GOING. Last line: `N passed, M failed`; exit status 1 on a mismatch.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use std.textio.all;

entity cosim_tb is
end entity cosim_tb;

architecture sim of cosim_tb is
    constant COUNT : natural := {{ count }};
    constant LAT : natural := {{ latency }};
    constant DEPTH : natural := LAT + 1;
    constant NCOL : natural := {{ columns.len() }};
    constant MAXW : natural := {{ max_width }};
    constant BUBBLE_THR : unsigned(31 downto 0) := x"{{ "{:08x}"|format(bubble_thr) }}";
    constant STALL_THR : unsigned(31 downto 0) := x"{{ "{:08x}"|format(stall_thr) }}";
    constant SEED : unsigned(31 downto 0) := x"{{ "{:08x}"|format(seed) }}";
    constant KEEP_GOING : boolean := {{ keep_going }};

    subtype word_t is unsigned(MAXW - 1 downto 0);
    type row_t is array (0 to NCOL - 1) of word_t;
    type ring_t is array (0 to DEPTH - 1) of row_t;
    type slots_t is array (0 to LAT - 1) of integer;
    type flags_t is array (0 to LAT - 1) of boolean;

    signal clk, rst, ce, in_valid : std_logic := '0';
{%- for d in drives %}
    signal {{ d.0 }} : unsigned({{ d.1 - 1 }} downto 0) := (others => '0');
{%- endfor %}
    signal out_valid : std_logic;
    signal result : unsigned({{ out_width - 1 }} downto 0);
{%- for p in probes %}
    signal {{ p.0 }} : {{ p.1 }};
{%- endfor %}

    -- Lowercase hexadecimal without leading zeros (as the other testbenches print), x for a
    -- digit that is not 0/1.
    function hex(v : unsigned) return string is
        constant DIGITS : natural := (v'length + 3) / 4;
        constant CHARS : string(1 to 16) := "0123456789abcdef";
        variable x : unsigned(4 * DIGITS - 1 downto 0) := resize(v, 4 * DIGITS);
        variable s : string(1 to DIGITS);
        variable nibble : unsigned(3 downto 0);
    begin
        for i in 0 to DIGITS - 1 loop
            nibble := x(4 * i + 3 downto 4 * i);
            if is_x(std_ulogic_vector(nibble)) then
                s(DIGITS - i) := 'x';
            else
                s(DIGITS - i) := CHARS(to_integer(nibble) + 1);
            end if;
        end loop;
        for i in 1 to DIGITS loop
            if s(i) /= '0' then
                return s(i to DIGITS);
            end if;
        end loop;
        return "0";
    end function;
begin
    dut : entity work.{{ top }} port map (
        clk => clk, rst => rst, ce => ce, in_valid => in_valid,
{%- for d in drives %}
        {{ d.0 }} => {{ d.0 }},
{%- endfor %}
{%- for p in probes %}
        {{ p.0 }} => {{ p.0 }},
{%- endfor %}
        out_valid => out_valid, result => result
    );

    main : process
        file vf : text;
        file fo : text;
        variable status : file_open_status;
        variable l, ol : line;
        variable ring : ring_t;
        variable slot : slots_t := (others => -1);
        variable bad : flags_t := (others => false);
        variable rng : unsigned(31 downto 0) := SEED;
        variable next_vector, done, passed, failed, cycle, loaded : integer := 0;
        variable stop, ce_now, valid_now, writing : boolean := false;

        procedure say(text : string) is
            variable msg : line;
        begin
            write(msg, text);
            writeline(output, msg);
        end procedure;

        procedure tick is
        begin
            wait for 1 ns;
            clk <= '1';
            wait for 1 ns;
            clk <= '0';
            cycle := cycle + 1;
        end procedure;

        procedure next_rand is
        begin
            rng := rng xor shift_left(rng, 13);
            rng := rng xor shift_right(rng, 17);
            rng := rng xor shift_left(rng, 5);
        end procedure;

        -- One hexadecimal field of a vectors line.
        procedure read_hex(value : out word_t; ok : out boolean) is
            variable ch : character;
            variable good : boolean;
            variable acc : word_t := (others => '0');
            variable digit : integer;
            variable any : boolean := false;
        begin
            loop
                read(l, ch, good);
                exit when not good or ch /= ' ';
            end loop;
            while good and ch /= ' ' loop
                case ch is
                    when '0' to '9' => digit := character'pos(ch) - character'pos('0');
                    when 'a' to 'f' => digit := character'pos(ch) - character'pos('a') + 10;
                    when 'A' to 'F' => digit := character'pos(ch) - character'pos('A') + 10;
                    when others => any := false; exit;
                end case;
                acc := shift_left(acc, 4);
                acc(3 downto 0) := to_unsigned(digit, 4);
                any := true;
                read(l, ch, good);
            end loop;
            value := acc;
            ok := any;
        end procedure;

        -- Reads vectors up to index j into the ring.
        procedure load(j : integer) is
            variable ok : boolean;
        begin
            while loaded <= j loop
                if endfile(vf) then
                    say("error: the vectors file ends before its " & integer'image(COUNT) & " vectors");
                    say("0 passed, 0 failed");
                    std.env.stop(2);
                end if;
                readline(vf, l);
                for k in 0 to NCOL - 1 loop
                    read_hex(ring(loaded mod DEPTH)(k), ok);
                    if not ok then
                        say("error: vector " & integer'image(loaded) & ": column " & integer'image(k) & " is not hexadecimal");
                        say("0 passed, 0 failed");
                        std.env.stop(2);
                    end if;
                end loop;
                loaded := loaded + 1;
            end loop;
        end procedure;

        procedure drive(j : integer) is
        begin
{%- for d in drives %}
            {{ d.0 }} <= resize(ring(j mod DEPTH)({{ d.2 }}), {{ d.1 }});
{%- endfor %}
        end procedure;

        -- Anything on the inputs of a bubble: the design must not load it.
        procedure drive_noise is
        begin
{%- for d in drives %}
            {{ d.0 }} <= resize(rng, {{ d.1 }});
{%- endfor %}
        end procedure;

        procedure show_inputs(j : integer) is
        begin
            say("  inputs: c=0x" & hex(ring(j mod DEPTH)(0)) & " n=0x" & hex(ring(j mod DEPTH)(1)) & " coef=0x" & hex(ring(j mod DEPTH)(2)));
        end procedure;

        procedure mismatch(j, s : integer; stage, reg, format : string; want, got : unsigned) is
        begin
            say("MISMATCH at vector " & integer'image(j) & " (cycle " & integer'image(cycle) & "): first differing stage " & integer'image(s) & " of " & integer'image(LAT) & ", " & stage);
            show_inputs(j);
            say("  " & reg & " (" & format & "): expected 0x" & hex(want) & " actual 0x" & hex(got));
            stop := true;
        end procedure;

        -- Compares stage kk against vector j (-1: a bubble); sets stop on a mismatch.
        procedure check_stage(kk, j : integer) is
            variable got : boolean;
        begin
            case kk is
{%- for s in stages %}
                when {{ loop.index0 }} =>
                    got := {{ s.valid_probe }} = '1';
                    if got /= (j >= 0) then
                        say("MISMATCH at cycle " & integer'image(cycle) & ": stage {{ s.index }} ({{ s.name }}) valid is " & integer'image(boolean'pos(got)) & ", expected " & integer'image(boolean'pos(j >= 0)));
                        if j >= 0 then
                            show_inputs(j);
                        end if;
                        stop := true;
{%- for r in s.regs %}
                    elsif j >= 0 and {{ r.0 }} /= resize(ring(j mod DEPTH)({{ r.2 }}), {{ r.3 }}) then
                        mismatch(j, {{ s.index }}, "{{ s.name }}", "{{ r.1 }}", "{{ r.4 }}", resize(ring(j mod DEPTH)({{ r.2 }}), {{ r.3 }}), {{ r.0 }});
{%- endfor %}
                    end if;
{%- endfor %}
                when others => null;
            end case;
        end procedure;
    begin
        file_open(status, vf, "{{ vectors }}", read_mode);
        if status /= open_ok then
            say("error: cannot open {{ vectors }}");
            say("0 passed, 0 failed");
            std.env.stop(2);
        end if;
        readline(vf, l);
{%- if !outputs.is_empty() %}
        file_open(fo, "{{ outputs }}", write_mode);
        writing := true;
{%- endif %}
        say("loaded " & integer'image(COUNT) & " vectors for configuration {{ hash }}");
        flush(output);
        rst <= '1';
        ce <= '1';
        in_valid <= '1';
        if COUNT > 0 then
            load(0);
            drive(0);
        end if;
        tick;
        tick;
        rst <= '0';
        for k in 0 to LAT - 1 loop
            check_stage(k, -1);
        end loop;
        while done < COUNT and not stop loop
            next_rand;
            ce_now := rng >= STALL_THR;
            next_rand;
            valid_now := next_vector < COUNT and rng >= BUBBLE_THR;
            next_rand;
            if valid_now then
                load(next_vector);
                drive(next_vector);
            else
                drive_noise;
            end if;
            if ce_now then
                ce <= '1';
            else
                ce <= '0';
            end if;
            if valid_now then
                in_valid <= '1';
            else
                in_valid <= '0';
            end if;
            tick;
            if ce_now then
                for k in LAT - 1 downto 1 loop
                    slot(k) := slot(k - 1);
                    bad(k) := bad(k - 1);
                end loop;
                slot(0) := -1;
                bad(0) := false;
                if valid_now then
                    slot(0) := next_vector;
                    next_vector := next_vector + 1;
                end if;
            end if;
            for k in 0 to LAT - 1 loop
                exit when stop;
                check_stage(k, slot(k));
                if stop and KEEP_GOING then
                    if slot(k) >= 0 then
                        bad(k) := true;
                    end if;
                    stop := false;
                end if;
            end loop;
            if not stop and ((out_valid = '1') /= (slot(LAT - 1) >= 0)
                    or (slot(LAT - 1) >= 0 and result /= resize(ring(slot(LAT - 1) mod DEPTH)(NCOL - 1), {{ out_width }}))) then
                say("MISMATCH at cycle " & integer'image(cycle) & ": output port differs from the last stage");
                if KEEP_GOING then
                    bad(LAT - 1) := true;
                else
                    stop := true;
                end if;
            end if;
            if stop then
                failed := failed + 1;
            elsif ce_now and slot(LAT - 1) >= 0 then
                if writing then
                    write(ol, hex(result));
                    writeline(fo, ol);
                end if;
                if bad(LAT - 1) then
                    failed := failed + 1;
                else
                    passed := passed + 1;
                end if;
                done := done + 1;
            end if;
        end loop;
        if stop and done + failed < COUNT then
            say("stopped at the first mismatch: " & integer'image(COUNT - done - failed) & " vectors not run");
        end if;
        say("stats vectors=" & integer'image(passed + failed) & " cycles=" & integer'image(cycle));
        say(integer'image(passed) & " passed, " & integer'image(failed) & " failed");
        flush(output);
        if failed > 0 then
            std.env.stop(1);
        end if;
        -- Nothing left to happen: the simulation ends, exit status 0.
        wait;
    end process;
end architecture sim;
