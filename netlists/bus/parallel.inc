* A parallel hybrid bus on the flagship's body, tyres and driver (issue 14; thesis figs. 2-7,
* 2-8): the flagship's engine and traction motor on one shaft, the engine through a friction
* clutch, then the conventional bus's five-speed automatic and final drive; the flagship's
* battery. Rule-based energy management (parallel_ems): electric launch, the engine on above
* a power threshold, load-levelling on SOC. Everything but the speed reference (node vref,
* m/s) and the analysis; included by netlists/bus/parallel_hybrid_bus.cir. Every value is
* traced in docs/validation/drive-trains.md.
*
* ---- the design values a study changes (-p NAME=VALUE, .step param NAME ...) ----
* the EMS's engine-on and -off shaft powers (W), its SOC gain (W per unit SOC) and the SOC below
* which the engine runs whenever it can, the start SOC (the EMS's target too), the engine's
* torque lag (s), the final drive's efficiency and ratio, the largest wheel torque the driver
* asks for (N*m), the SOC from which the motor's assist tapers to none at soc_min (0: ADVISOR's
* full assist at any SOC). The values are a charge-sustaining setting (stop 20); stop 19's
* charge-depleting one was p_on=15e3 p_off=5e3 k_soc=2e6 soc_min=0.55 soc_assist=0.
.param p_on=5e3 p_off=2e3 k_soc=5e6 soc_min=0.59 soc0_par=0.6 eng_lag=0.3 fd_eta=0.95 fd=5.57 tw=30000
.param soc_assist=0.8
*
* ---- drive cycle and automatic driver: the flagship's; traction is the shaft torque demand ----
Avs body v velocity_sensor
Adrv vref v trac brk driver m=19500 r=0.47 cd=0.65 area=7.4 rho=1.29 cr=0.012
+ kp=9000 ki=4500 tf=0.5 t_max={tw} b_max=60000 b_stop=20000 trace={trace}
* brake blending: regeneration up to the motor's 440 N*m in second gear at the wheels
* (440*1.91*5.57/0.9 = 5.2 kN*m), faded out toward standstill; friction for the rest
Ablend brk v regen fric brake_blend t_regen=5200 v_full=3 v_zero=1
Afcmd fric fcmd gain k=2.5e-5
* the demand at the shaft: full traction asks for the engine's and the motor's torque together
* (895.4 + 440 N*m); regeneration through second gear
Atdem trac regen tdem sum k1={1335.4/tw} k2={-0.9/(1.91*5.57)}
Aws mshaft wsh speed_sensor
Aems tdem wsh soc ecmd mcmd ccmd parallel_ems c_max=2000 w_launch=95 w_off=88 p_on={p_on} p_off={p_off}
+ soc_target={soc0_par} k_soc={k_soc} soc_min={soc_min} soc_max=0.8 t_eng_max=895.4 p_eng_max=150e3 t_mot_max=440
+ p_mot_max=140e3 t_dwell=2 soc_assist={soc_assist}
* ---- engine (the flagship's), its inertia, the clutch to the motor's shaft ----
Aeng eshaft ecmd engine fuel_map="../data/engine_map_FC_CI171.csv" wot="../data/engine_max_torque_FC_CI171.csv"
+ trq_scale=1.0875 p_max=150e3 w_max=261.8 w_idle=87.96 g_idle=20 t={eng_lag}
Aje eshaft inertia j=2.25
Acl eshaft mshaft ccmd clutch
* ---- traction motor (the flagship's) on the shaft, its rotor and the gearbox input ----
Amot dc 0 mshaft mcmd map_machine tau_max=440 p_max=140e3 v_min=300 map="../data/motor_map_MC_AC75.csv"
+ spd_scale=1.52 trq_scale=1.6228
Ajm mshaft inertia j=0.5
Agb mshaft gbout v dmd gearbox ratios="3.51 1.91 1.43 1.00 0.74" eta="0.9474"
+ up_light="2.5 5 8 12" up_full="3.5 7 11 15" t_shift=0 c_sync=1500 t_min=2
Admd trac dmd gain k={1/tw}
* ---- final drive, brake, wheel, body (the flagship's) ----
Afd gbout hub gear ratio={fd} eta={fd_eta}
Abrake hub fcmd brake tau_max=40000 w_reg=0.05
Awh hub body rolling_wheel r=0.47 j=27
Aveh body vehicle_body m=19500 cd=0.65 area=7.4 rho=1.29 cr=0.012
* ---- DC bus: the flagship's battery ----
Abat dc 0 amb soc battery ns=168 np=5 ocv_file="../data/li_cell_voc.csv" r_file="../data/li_cell_r.csv"
+ cap_file="../data/li_cell_capacity.csv" mcp=300.7 ha=0.297 soc0={soc0_par} t0=298.15 soc_out=1
Aamb amb 0 temperature_source value=298.15
