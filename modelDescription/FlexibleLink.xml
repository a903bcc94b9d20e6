<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="FlexibleLink" guid="{ed7aa3bb-d2e3-48d2-8768-6428343110bb}" description="Flexible link rotating in the horizontal plane: hub inertia Iz, Euler-Bernoulli beam (rho, L, EI) with N = 1..4 clamped-free modes normalised to 1 at the tip, optional tip payload (m_p, J_p) and damping Cs = beta_s K. Equations of motion M(q) [theta_ddot; q_ddot] + C [theta_dot; q_dot] + [0; K q + Cs q_dot] = [1; 0] (u + tau_d): the plant of Ozguney &amp; Burkan with the paper&apos;s mass-matrix errors corrected. Inputs u and tau_d are held over each communication step." version="0.1.0" generationTool="flexlink-fmi 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="FlexibleLink" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="FlexibleLink" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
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
    <Unit name="kg.m">
      <BaseUnit kg="1" m="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg.m2/s">
      <BaseUnit kg="1" m="2" s="-1"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/rad">
      <BaseUnit m="1" rad="-1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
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
    <ScalarVariable name="n_modes" valueReference="0" description="Number of assumed clamped-free modes N (1..4)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="4" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="rho" valueReference="1" description="Linear density of the link" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m" start="0.7597"/>
    </ScalarVariable>
    <ScalarVariable name="L" valueReference="2" description="Length of the link" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.22"/>
    </ScalarVariable>
    <ScalarVariable name="EI" valueReference="3" description="Bending stiffness of the link" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m2" start="2.69"/>
    </ScalarVariable>
    <ScalarVariable name="Iz" valueReference="4" description="Moment of inertia of the hub" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0007424"/>
    </ScalarVariable>
    <ScalarVariable name="m_p" valueReference="5" description="Tip payload mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="J_p" valueReference="6" description="Tip payload rotary inertia" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="beta_s" valueReference="7" description="Stiffness-proportional damping coefficient (Cs = beta_s K)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_start" valueReference="8" description="Initial hub angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot_start" valueReference="9" description="Initial hub angular velocity" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_start[1]" valueReference="10" description="Initial modal coordinate of mode 1 (tip-normalised)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_start[2]" valueReference="11" description="Initial modal coordinate of mode 2 (tip-normalised)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_start[3]" valueReference="12" description="Initial modal coordinate of mode 3 (tip-normalised)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="q_start[4]" valueReference="13" description="Initial modal coordinate of mode 4 (tip-normalised)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="disturbance" valueReference="14" description="0: no built-in disturbance; 1: the hub torque d0 S5((t - 2)/0.5) (1 - S5((t - 8)/0.5)) (0.5 + sin(2 pi (t - 2))), with S5(x) = 10x^3 - 15x^4 + 6x^5 on [0, 1] (0 below, 1 above), is added to tau_d and evaluated at every integrator stage" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="d0" valueReference="15" description="Amplitude d0 of the built-in disturbance profile" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="integrator" valueReference="16" description="Internal integrator: 0 classical RK4, 1 Butcher&apos;s 6th-order RK" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="max_substep" valueReference="17" description="Largest internal substep; each DoStep takes ceil(h / max_substep) equal substeps ending exactly at tc + h. 0 (default): the least work within 1e-9 for n_modes with RK6 (1e-4 s for N = 1, 5e-5 s for N = 2, 2e-5 s for N = 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="100" description="Hub torque, held constant over each communication step" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="tau_d" valueReference="101" description="External disturbance torque at the hub, held constant over each communication step" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="200" description="Hub angle (a continuous state)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" nominal="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="201" description="Hub angular velocity (a continuous state)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" nominal="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="q[1]" valueReference="202" description="Modal coordinate of mode 1 (tip-normalised: the tip deflection for N = 1); a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" nominal="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="q[2]" valueReference="203" description="Modal coordinate of mode 2 (0 when n_modes &lt; 2); a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" nominal="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="q[3]" valueReference="204" description="Modal coordinate of mode 3 (0 when n_modes &lt; 3); a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" nominal="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="q[4]" valueReference="205" description="Modal coordinate of mode 4 (0 when n_modes &lt; 4); a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" nominal="1e-5"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot[1]" valueReference="206" description="Rate of the modal coordinate of mode 1; a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot[2]" valueReference="207" description="Rate of the modal coordinate of mode 2; a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot[3]" valueReference="208" description="Rate of the modal coordinate of mode 3; a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="q_dot[4]" valueReference="209" description="Rate of the modal coordinate of mode 4; a continuous state" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" nominal="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="w_tip" valueReference="210" description="Tip deflection phi(L)^T q" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="w_tip_dot" valueReference="211" description="Rate of the tip deflection" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="x_tip" valueReference="212" description="Tip position in the plane, x = L cos(theta) - w_tip sin(theta)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y_tip" valueReference="213" description="Tip position in the plane, y = L sin(theta) + w_tip cos(theta)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="energy" valueReference="214" description="Total mechanical energy T + U" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="momentum" valueReference="215" description="Hub angular momentum (I0 + q^T D q) theta_dot + bv^T q_dot" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m2/s"/>
    </ScalarVariable>
    <ScalarVariable name="m_eff" valueReference="216" description="Effective inertia of the reduced (collocated) dynamics" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <ScalarVariable name="tau_d_total" valueReference="217" description="Total disturbance torque applied at the end of the last step (input tau_d plus the built-in profile); in Model Exchange at the time of the last fmi2SetTime" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="M_theta_theta" valueReference="218" description="Mass-matrix entry M[theta,theta] = I0 + q^T D q" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m2"/>
    </ScalarVariable>
    <ScalarVariable name="M_theta_q1" valueReference="219" description="Mass-matrix entry M[theta,q1] = bv[1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m"/>
    </ScalarVariable>
    <ScalarVariable name="M_q1q1" valueReference="220" description="Mass-matrix entry M[q1,q1] = Mee[1,1]" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="elastic_energy" valueReference="221" description="Energy stored in the elastic coordinates, E_el = 1/2 q^T K q + 1/2 q_dot^T Mee q_dot (strain energy plus the kinetic energy of the modal motion in the rotating frame): 0 exactly when the link is straight and at rest relative to the hub" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="omega_1" valueReference="222" description="Lowest natural frequency of the arm linearised at rest with a free hub (constant after initialization)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="tip_coupling" valueReference="223" description="Tip coupling G = sum_i (Mee^-1 bv)_i: the tip acceleration the hub acceleration causes per rad/s2, with the sign removed (constant after initialization)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/rad"/>
    </ScalarVariable>
    <ScalarVariable name="der(theta)" valueReference="230" description="Time derivative of the continuous state theta: theta_dot" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="21"/>
    </ScalarVariable>
    <ScalarVariable name="der(theta_dot)" valueReference="231" description="Hub angular acceleration theta_ddot = (u + tau_d - h) / m_eff (docs/model.md, section &apos;Reduced dynamics&apos;)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="22"/>
    </ScalarVariable>
    <ScalarVariable name="der(q[1])" valueReference="232" description="Time derivative of the continuous state q[1]: q_dot[1] (exactly 0 while mode 1 is inactive, n_modes &lt; 1)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="23"/>
    </ScalarVariable>
    <ScalarVariable name="der(q[2])" valueReference="233" description="Time derivative of the continuous state q[2]: q_dot[2] (exactly 0 while mode 2 is inactive, n_modes &lt; 2)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="24"/>
    </ScalarVariable>
    <ScalarVariable name="der(q[3])" valueReference="234" description="Time derivative of the continuous state q[3]: q_dot[3] (exactly 0 while mode 3 is inactive, n_modes &lt; 3)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="25"/>
    </ScalarVariable>
    <ScalarVariable name="der(q[4])" valueReference="235" description="Time derivative of the continuous state q[4]: q_dot[4] (exactly 0 while mode 4 is inactive, n_modes &lt; 4)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="26"/>
    </ScalarVariable>
    <ScalarVariable name="der(q_dot[1])" valueReference="236" description="Modal acceleration q_ddot[1] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[1]; exactly 0 while mode 1 is inactive" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="27"/>
    </ScalarVariable>
    <ScalarVariable name="der(q_dot[2])" valueReference="237" description="Modal acceleration q_ddot[2] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[2]; exactly 0 while mode 2 is inactive" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="28"/>
    </ScalarVariable>
    <ScalarVariable name="der(q_dot[3])" valueReference="238" description="Modal acceleration q_ddot[3] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[3]; exactly 0 while mode 3 is inactive" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="29"/>
    </ScalarVariable>
    <ScalarVariable name="der(q_dot[4])" valueReference="239" description="Modal acceleration q_ddot[4] = (Mee^-1 (theta_dot^2 D q - K q - Cs q_dot) - Mee^-1 bv theta_ddot)[4]; exactly 0 while mode 4 is inactive" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="30"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="21" dependencies="21" dependenciesKind="dependent"/>
      <Unknown index="22" dependencies="22" dependenciesKind="dependent"/>
      <Unknown index="23" dependencies="23" dependenciesKind="dependent"/>
      <Unknown index="24" dependencies="24" dependenciesKind="dependent"/>
      <Unknown index="25" dependencies="25" dependenciesKind="dependent"/>
      <Unknown index="26" dependencies="26" dependenciesKind="dependent"/>
      <Unknown index="27" dependencies="27" dependenciesKind="dependent"/>
      <Unknown index="28" dependencies="28" dependenciesKind="dependent"/>
      <Unknown index="29" dependencies="29" dependenciesKind="dependent"/>
      <Unknown index="30" dependencies="30" dependenciesKind="dependent"/>
      <Unknown index="31" dependencies="23 24 25 26" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="32" dependencies="27 28 29 30" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="33" dependencies="21 23 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="34" dependencies="21 23 24 25 26" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="35" dependencies="22 23 24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="36" dependencies="22 23 24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="37" dependencies="23 24 25 26" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies="23 24 25 26" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies="23 24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="45" dependencies="22" dependenciesKind="dependent"/>
      <Unknown index="46" dependencies="19 20 22 23 24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="47" dependencies="27" dependenciesKind="dependent"/>
      <Unknown index="48" dependencies="28" dependenciesKind="dependent"/>
      <Unknown index="49" dependencies="29" dependenciesKind="dependent"/>
      <Unknown index="50" dependencies="30" dependenciesKind="dependent"/>
      <Unknown index="51" dependencies="19 20 22 23 24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="52" dependencies="19 20 22 23 24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="53" dependencies="19 20 22 23 24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="19 20 22 23 24 25 26 27 28 29 30" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
