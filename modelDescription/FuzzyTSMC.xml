<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FuzzyTSMC" guid="{951c3f7d-d23b-4c8f-9bd2-572471d1d6b5}" description="Fuzzy terminal sliding mode controller of a flexible link (Ozguney &amp; Burkan, with the paper&apos;s errors corrected): by default a collocated TSMC on the hub, s = e_dot + lambda S_p(e) with e = theta - theta_d and u = h_hat + m_hat [a_r - k S_r(s) - k_b sat(s / phi_b)], whose exponents p and r a fuzzy system schedules from e and w_tip (p through a first-order filter); or the paper&apos;s two-channel law. S_a(x) is the signed power |x|^a sign(x), replaced by l1 x + l2 x |x| inside |x| &lt; eps so that it is continuously differentiable. Sampled-data: DoStep(tc, h) computes u for tc + h from the inputs set before the call (Gauss-Seidel plant-then-controller: no delay; Jacobi: one step)." version="0.1.0" generationTool="flexlink-fmi 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FuzzyTSMC" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m2">
      <BaseUnit kg="1" m="3" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/m">
      <BaseUnit m="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Changes of the FMU&apos;s state (initialization, termination, reset)"/>
    <Category name="logStatusWarning" description="Calls that returned fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi2Discard"/>
    <Category name="logStatusError" description="Calls that returned fmi2Error"/>
    <Category name="logStatusFatal" description="Calls that returned fmi2Fatal"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" tolerance="1e-9" stepSize="0.0001"/>
  <ModelVariables>
    <ScalarVariable name="law" valueReference="0" description="Control law: 0 collocated TSMC on the hub (the default, for which the Lyapunov decrease holds), 1 the paper&apos;s two-channel law on (theta, q[1]), of which only the hub torque can be applied, 2 the tip-rate law (s gains a tip-rate term that damps the elastic modes; robust gain over the uncertainty box; reaching term limited for the communication step)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="fuzzy" valueReference="1" description="Schedule p and r with the Mamdani fuzzy system of the paper (inputs sat(e / E1) and sat(w_tip / E2), 25 rules; p in [0.54, 0.96], r = 2p - 1); false uses p_fixed and r_fixed" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="p_fixed" valueReference="2" description="Exponent p of the sliding variable when fuzzy is false, in (0.5, 1]" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.75"/>
    </ScalarVariable>
    <ScalarVariable name="r_fixed" valueReference="3" description="Exponent r of the reaching law when fuzzy is false, in (0, 1]" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="lambda" valueReference="4" description="Sliding-surface gain lambda (paper law: Lambda_11)" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="5" description="Reaching-law gain k (paper law: K_gain_11)" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_b" valueReference="6" description="Boundary-layer robust gain k_b (0 turns the term off)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s2" start="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="phi_b" valueReference="7" description="Boundary-layer width phi_b" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="eps_e" valueReference="8" description="Regularisation band eps of S_p(e)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="eps_s" valueReference="9" description="Regularisation band eps of S_r(s); |s| &lt;= eps_s counts as reached" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="tau_p" valueReference="10" description="Time constant of the filter on the scheduled p" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="E1" valueReference="11" description="Scale of the fuzzy input sat(e / E1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="E2" valueReference="12" description="Scale of the fuzzy input sat(w_tip / E2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="lambda2" valueReference="13" description="Paper law: Lambda_22 of the flexible channel" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="k2" valueReference="14" description="Paper law: K_gain_22 of the flexible channel" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="rho_xi" valueReference="15" description="Paper law: bound rho_xi of the robust term xi = -rho_xi Y_r^T s / |Y_r^T s| with Y_r the regressor of the paper&apos;s law (default: the paper&apos;s value; 0 turns the term off)" causality="parameter" variability="fixed" initial="exact">
      <Real start="25963.0"/>
    </ScalarVariable>
    <ScalarVariable name="nominal.n_modes" valueReference="16" description="Nominal model: number of assumed modes N (1..4)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="nominal.rho" valueReference="17" description="Nominal model: linear density of the link" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m" start="0.7597"/>
    </ScalarVariable>
    <ScalarVariable name="nominal.L" valueReference="18" description="Nominal model: length of the link" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.22"/>
    </ScalarVariable>
    <ScalarVariable name="nominal.EI" valueReference="19" description="Nominal model: bending stiffness" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m2" start="2.69"/>
    </ScalarVariable>
    <ScalarVariable name="nominal.Iz" valueReference="20" description="Nominal model: hub inertia" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0007424"/>
    </ScalarVariable>
    <ScalarVariable name="nominal.m_p" valueReference="21" description="Nominal model: tip payload mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="nominal.J_p" valueReference="22" description="Nominal model: tip payload rotary inertia" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="nominal.beta_s" valueReference="23" description="Nominal model: stiffness-proportional damping" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="trajectory" valueReference="24" description="Reference: 0 bump theta_d = A 64 tau^3 (1 - tau)^3 with tau = (t - t0)/T in (0, 1), else 0; 1 windowed sine theta_d = A S5((t - t0)/Tw) sin(2 pi f (t - t0)) for t &gt; t0 with S5(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1]; 2 the inputs theta_d_in, theta_d_dot_in, theta_d_ddot_in" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="bump.amplitude" valueReference="25" description="Bump amplitude A" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.15"/>
    </ScalarVariable>
    <ScalarVariable name="bump.start" valueReference="26" description="Bump start time t0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="bump.duration" valueReference="27" description="Bump duration T" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="sine.amplitude" valueReference="28" description="Sine amplitude A" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.032"/>
    </ScalarVariable>
    <ScalarVariable name="sine.frequency" valueReference="29" description="Sine frequency f" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="sine.start" valueReference="30" description="Sine start time t0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="sine.window" valueReference="31" description="Length Tw of the S5 fade-in window of the sine" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="2.5"/>
    </ScalarVariable>
    <ScalarVariable name="gamma" valueReference="32" description="Tip-rate law: gain gamma of the tip-rate term of s = e_dot + lambda S_p(e) + gamma w_dot, with w_dot the sum of the measured modal rates of the nominal model&apos;s modes (tip-normalised modes: the tip rate); on the sliding surface it damps the elastic modes. 1 - gamma G must stay &gt; 0 over the uncertainty box (G: tip coupling)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/m" start="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="reaching_fraction" valueReference="33" description="Tip-rate law: fraction beta in (0, 1) of |s| that one held step may remove; the reaching term is limited to beta |s| / h for the communication step h" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="uncertainty.length" valueReference="34" description="Tip-rate law: relative error of the link length the robust gain covers, L in [L_nominal (1 - x), L_nominal (1 + x)]" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="uncertainty.payload" valueReference="35" description="Tip-rate law: largest tip payload the robust gain covers, as a fraction of the link&apos;s mass rho L, added to the nominal m_p" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="uncertainty.stiffness" valueReference="36" description="Tip-rate law: relative error of the bending stiffness EI the robust gain covers" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="uncertainty.damping" valueReference="37" description="Tip-rate law: largest stiffness-proportional damping beta_s the robust gain covers, added to the nominal beta_s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="100" description="Measured hub angle (the plant at tc + h when DoStep(tc, h) is called)" causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="101" description="Measured hub angular velocity" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q[1]" valueReference="102" description="Measured modal coordinate of mode 1" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q[2]" valueReference="103" description="Measured modal coordinate of mode 2" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q[3]" valueReference="104" description="Measured modal coordinate of mode 3" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q[4]" valueReference="105" description="Measured modal coordinate of mode 4" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot[1]" valueReference="106" description="Measured rate of mode 1" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot[2]" valueReference="107" description="Measured rate of mode 2" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot[3]" valueReference="108" description="Measured rate of mode 3" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot[4]" valueReference="109" description="Measured rate of mode 4" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="w_tip" valueReference="110" description="Measured tip deflection (second input of the fuzzy scheduler)" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_in" valueReference="111" description="External reference angle (trajectory = 2)" causality="input" variability="continuous">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_dot_in" valueReference="112" description="External reference rate (trajectory = 2)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_ddot_in" valueReference="113" description="External reference acceleration (trajectory = 2)" causality="input" variability="continuous">
      <Real unit="rad/s2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="200" description="Hub torque for tc + h, computed in DoStep(tc, h) from the inputs set before the call: hold it over the next step (Gauss-Seidel plant-then-controller: no delay; Jacobi: one step of delay)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d" valueReference="201" description="Reference angle at the last sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_dot" valueReference="202" description="Reference rate at the last sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d_ddot" valueReference="203" description="Reference acceleration at the last sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="e" valueReference="204" description="Tracking error theta - theta_d" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="e_dot" valueReference="205" description="Rate of the tracking error" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="s" valueReference="206" description="Sliding variable s = e_dot + lambda S_p(e) (paper law: first channel)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="V" valueReference="207" description="Lyapunov function: s^2/2 (collocated), s^T M_hat s / 2 (paper law)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference="208" description="Exponent p in s (the filtered scheduled value)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="r" valueReference="209" description="Exponent r of the reaching law" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="alpha" valueReference="210" description="alpha of the finite-time inequality dV/dt &lt;= -alpha V^n for the current r, with the controller&apos;s nominal model (c = 1)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="n" valueReference="211" description="n = (1 + r)/2 of the finite-time inequality" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="m_hat" valueReference="212" description="Nominal effective inertia m_hat of the reduced dynamics" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <ScalarVariable name="s2" valueReference="213" description="Paper law: sliding variable of the flexible channel (0 for the collocated law)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="tau2_unapplied" valueReference="214" description="Paper law: the torque tau_2 the law asks of the unactuated flexible coordinate (not applied)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="p_fuzzy" valueReference="215" description="The scheduled p before the filter (p_fixed when fuzzy is false)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="band" valueReference="216" description="The band outside which V is claimed to decrease at every sample: max(eps_s, phi_b) for laws 0 and 1; for the tip-rate law the quasi-sliding band max(eps_s, phi_b, 2 h k_robust / beta, (2 h k / beta)^(1/(1-r))) for the communication step h" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="k_robust" valueReference="217" description="Robust reaching gain in use: k_b for laws 0 and 1; for the tip-rate law k_b plus the bound on the model error over the uncertainty box at the measured state, divided by the smallest input-gain ratio c_min" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="53" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="55" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="56" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="58" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="59" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="60" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="61" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="62" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="63" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="64" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="65" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="66" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="67" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="68" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="69" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="70" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
