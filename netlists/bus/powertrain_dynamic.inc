* The series hybrid bus with dynamic machines and power electronics (issue 15, part 3; thesis 9.1
* item 1): the flagship (netlists/bus/powertrain.inc) with its two efficiency-map machines replaced
* by PMSM dq models under field-oriented control, each fed by an averaged inverter with conduction
* and switching losses, and the battery behind a bidirectional DC/DC converter that regulates the
* DC link. Body, tyres, driver, brakes, engine and energy management are the flagship's, value for
* value. Every value is traced in docs/validation/dynamic-bus.md.
*
* ---- the flagship's design values (powertrain.inc) ----
.param ns=168 np=5 k_soc=500e3 gear_eta=0.9 eng_lag=1.5 p_on=5e3 p_off=2e3 w_ramp=40
* ---- the electrical design values of this variant ----
* the DC link's voltage (V) and capacitance (F); the converter's inductance (H) and resistance (Ohm);
* the battery's nominal voltage for the feed-forward (V) and its current limit (A); the current
* loops' bandwidth (rad/s; every current PI: kp = wc*L, ki = wc*R) and the DC link's voltage loop's
* (rad/s); the inverters' switching frequency (Hz)
.param v_link=750 c_link=2m l_dcdc=200u rl_dcdc=8m v_bat_nom=625 i_bat_max=500
+ wc_i=2000 wc_v=200 fsw=10k
* the IGBT/diode modules' threshold and slope (V, Ohm) and switching energies (J) at 600 V / 600 A
.param vce0=0.8 rce=1.5m vf0=0.9 rf=1.2m e_sw=0.1 e_rr=0.045
*
* ---- drive cycle and automatic driver (thesis 7.5, 7.6): the flagship's ----
Avs body v velocity_sensor
Adrv vref v trac brk driver m=19500 r=0.47 cd=0.65 area=7.4 rho=1.29 cr=0.012
+ kp=9000 ki=4500 tf=0.5 t_max=6375 p_max=126e3 b_max=60000 b_stop=20000 trace={trace}
Ablend brk v regen fric brake_blend t_regen=6375 v_full=3 v_zero=1
Amcmd trac regen mcmd sum k1=0.069013112 k2=-0.055900621
Afcmd fric fcmd gain k=2.5e-5
Agear mshaft hub gear ratio=16.1 eta={gear_eta}
Abrake hub fcmd brake tau_max=40000 w_reg=0.05
Awh hub body rolling_wheel r=0.47 j=27
Aveh body vehicle_body m=19500 cd=0.65 area=7.4 rho=1.29 cr=0.012
*
* ---- battery behind the bidirectional half bridge (battery on the low side) ----
Abat bat 0 amb soc battery ns={ns} np={np} ocv_file="../data/li_cell_voc.csv" r_file="../data/li_cell_r.csv"
+ cap_file="../data/li_cell_capacity.csv" mcp=300.7 ha=0.297 soc0=0.65 t0=298.15 soc_out=1
Aamb amb 0 temperature_source value=298.15
Aibat bat batl ibat current_sensor
Adcdc batl 0 dc 0 duty bidirectional l={l_dcdc} rl={rl_dcdc}
Cdc dc 0 {c_link}
* the DC link's bleeder (discharges it in a minute when parked; 5.6 W at 750 V)
Rbleed dc 0 100k
* the DC link's voltage loop: the low-side current reference is a PI of the voltage error plus the
* load current's feed-forward scaled to the low side; crossover wc_v with C's plant d/(C*s)
Avdc dc vdc voltage_sensor
Avbat batl vbat voltage_sensor
Avset vset constant value={v_link}
Aev vset vdc ev sum k1=1 k2=-1
Avpi ev iv pi kp={c_link*wc_v*v_link/v_bat_nom} ki={c_link*wc_v*wc_v*v_link/v_bat_nom/4}
+ min={-i_bat_max} max={i_bat_max} kt={wc_v}
Aiload dc dcl iload current_sensor
Aiff iv iload iref_u sum k1=1 k2={v_link/v_bat_nom}
Aisat iref_u iref saturation min={-i_bat_max} max={i_bat_max}
* the converter's current loop: L*di/dt = u - rl*i with duty = (v_lo - u)/v_link
Aei iref ibat ei sum k1=1 k2=-1
Aipi ei ui pi kp={wc_i*l_dcdc} ki={wc_i*rl_dcdc}
Aduty vbat ui duty sum k1={1/v_link} k2={-1/v_link}
*
* ---- traction motor: PMSM (140 kW, 440 N*m; values in docs/validation/dynamic-bus.md) under FOC ----
Aptr dcl dcm dcm 0 ptrac power_sensor
Amot dcm 0 mshaft vdm vqm idm iqm pmsm rs=25m ld=0.3m lq=0.45m psi=0.238 pp=4 j=0.06 b=0.01
+ vce0={vce0} rce={rce} vf0={vf0} rf={rf} fsw={fsw} e_sw={e_sw} e_rr={e_rr}
Amw mshaft wm speed_sensor
Amfoc mcmd idm iqm wm vdc vdm vqm foc rs=25m ld=0.3m lq=0.45m psi=0.238 pp=4 wc={wc_i} i_max=330
*
* ---- engine-generator set (thesis 6.2, 7.7): the flagship's engine, a PMSM generator under FOC ----
Aeng eshaft ecmd engine fuel_map="../data/engine_map_FC_CI171.csv" wot="../data/engine_max_torque_FC_CI171.csv"
+ trq_scale=1.0875 p_max=150e3 w_max=261.8 w_idle=87.96 g_idle=20 t={eng_lag}
* the flagship's 2.5 kg*m^2 of engine and generator: 2.0 here, the generator's rotor 0.5
Aje eshaft inertia j=2.0
Agen dcl 0 eshaft vdg vqg idg iqg pmsm rs=8m ld=0.3m lq=0.3m psi=0.29 pp=4 j=0.5 b=0.02
+ vce0={vce0} rce={rce} vf0={vf0} rf={rf} fsw={fsw} e_sw={e_sw} e_rr={e_rr}
Aws eshaft weng speed_sensor
Awramp wems wref rate_limiter rising={w_ramp} falling={-w_ramp}
Agc wref weng gcmd sum k1=200 k2=-200
Agfoc gcmd idg iqg weng vdc vdg vqg foc rs=8m ld=0.3m lq=0.3m psi=0.29 pp=4 wc={wc_i} i_max=700
*
* ---- energy management (thesis 7.7, 8.2): the flagship's ----
Aems ptrac soc weng wems ecmd ems soc_target=0.65 k_soc={k_soc} p_max=150e3 p_on={p_on} p_off={p_off}
+ w_on=167.55 w_idle=87.96 t_max=895.4
