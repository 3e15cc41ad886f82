<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="ankle"
  guid="{c739a790-b3c6-fa6c-8f90-bd719400c84f}"
  description="Muscle-driven human ankle: four Hill-type muscles (soleus, gastrocnemius medialis and lateralis, tibialis anterior) on a one-degree-of-freedom joint, after the thesis 'Application of Circuit Theory on Modeling of Lower Leg Muscles'"
  version="0.1.0"
  generationTool="ankle-fmu"
  variableNamingConvention="structured"
  numberOfEventIndicators="46">
  <ModelExchange
    modelIdentifier="ankle"
    needsExecutionTool="false"
    completedIntegratorStepNotNeeded="true"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>
  <CoSimulation
    modelIdentifier="ankle"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="1"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/><DisplayUnit name="deg/s" factor="57.29577951308232"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="ControlMode">
      <Enumeration>
        <Item name="musculotendon" value="1" description="Elastic tendon; fiber length is a state (MODEL.md 7)"/>
        <Item name="fiberLength" value="2" description="Rigid tendon; the fiber follows the joint (MODEL.md 8)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="ActivationInitialization">
      <Enumeration>
        <Item name="steadyState" value="1" description="Steady state of the excitation at exit of initialization"/>
        <Item name="given" value="2" description="Each muscle's initialActivation"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="MuscleModel">
      <Enumeration>
        <Item name="thesis" value="1" description="The thesis's Hill-type muscle as MODEL.md specifies it"/>
        <Item name="thelen2003" value="2" description="OpenSim 4.6's Thelen2003Muscle with gait2392's properties"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="JointMode">
      <Enumeration>
        <Item name="forwardDynamics" value="1" description="The FMU's own foot: I*domega/dt = sum r*FT + externalMoment (MODEL.md 9)"/>
        <Item name="prescribedKinematics" value="2" description="No joint equation: angleIn and angularVelocityIn drive the muscles; an external plant applies ankle.moment"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="FiberInitialization">
      <Enumeration>
        <Item name="equilibrium" value="1" description="Static equilibrium with the fiber at rest (longest root)"/>
        <Item name="tendonForce" value="2" description="From each muscle's initialTendonForce (the thesis's way)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings: clamped inputs, guards that act, leaving the fitted angle range"/>
    <Category name="logStatusError" description="Errors: refused calls and values"/>
    <Category name="logStatusFatal" description="Fatal errors"/>
    <Category name="logAll" description="Everything, including informational messages"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="0.2" tolerance="1e-06" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="controlMode" valueReference="1" description="How fiber and tendon share the musculotendon length (MODEL.md 7, 8)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ControlMode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="activationInitialization" valueReference="2" description="Where the initial activations come from (MODEL.md 10)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="ActivationInitialization" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="fiberInitialization" valueReference="3" description="Where the initial fiber lengths come from in musculotendon mode (MODEL.md 10)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="FiberInitialization" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.initialAngle" valueReference="10" description="theta(0), dorsiflexion positive" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.initialAngularVelocity" valueReference="11" description="omega(0), dorsiflexion positive" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.angleRangeMin" valueReference="12" description="Lower end of the angle range the path polynomials hold on; linear beyond" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="-0.7853981633974483"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.angleRangeMax" valueReference="13" description="Upper end of the angle range the path polynomials hold on; linear beyond" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.6108652381980153"/>
    </ScalarVariable>
    <ScalarVariable name="foot.inertia" valueReference="20" description="Moment of inertia of the foot about the ankle axis (thesis 3.27)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" start="0.0147663126"/>
    </ScalarVariable>
    <ScalarVariable name="muscles.forceLengthWidth" valueReference="30" description="width: width of the active force-length parabola (Guenther, thesis 3.4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="muscles.hillArel" valueReference="31" description="Arel: Hill's a/F0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="muscles.maxContractionVelocity" valueReference="32" description="vmax: maximum contraction velocity in optimal fiber lengths per second" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="muscles.hillBrel" valueReference="33" description="Brel = Arel*vmax: Hill's b/L0" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="muscles.activationTimeConstant" valueReference="34" description="Tact: activation time constant (Zajac, thesis 3.26)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="muscles.activationDeactivationRatio" valueReference="35" description="beta = Tact/Tdeact" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="muscles.eccentricForceRatio" valueReference="36" description="Fecc: maximum eccentric force over F0*fl (Guenther)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1.8"/>
    </ScalarVariable>
    <ScalarVariable name="muscles.eccentricSlopeFactor" valueReference="37" description="S: eccentric over concentric slope of force-velocity at v = 0 (Guenther)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="muscleModel" valueReference="4" description="Muscle formulation: the thesis's (MODEL.md) or OpenSim 4.6's Thelen2003Muscle" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="MuscleModel" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="jointMode" valueReference="5" description="What moves the joint: the FMU's foot (forwardDynamics) or an external plant through ankle.angleIn and ankle.angularVelocityIn (prescribedKinematics)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="JointMode" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.fmaxTendonStrain" valueReference="70" description="Thelen2003 (muscleModel = thelen2003): FmaxTendonStrain: tendon strain at F0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.033"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.fmaxMuscleStrain" valueReference="71" description="Thelen2003 (muscleModel = thelen2003): FmaxMuscleStrain: passive fiber strain at F0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.kShapeActive" valueReference="72" description="Thelen2003 (muscleModel = thelen2003): KshapeActive: width of the Gaussian active force-length curve" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.kShapePassive" valueReference="73" description="Thelen2003 (muscleModel = thelen2003): KshapePassive: exponential shape factor of the passive force-length curve" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="4.0"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.af" valueReference="74" description="Thelen2003 (muscleModel = thelen2003): Af: force-velocity shape factor" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.flen" valueReference="75" description="Thelen2003 (muscleModel = thelen2003): Flen: maximum normalized lengthening force" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="1.8"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.fvLinearExtrapThreshold" valueReference="76" description="Thelen2003 (muscleModel = thelen2003): fv_linear_extrap_threshold: force-velocity continued linearly beyond this fraction" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.95"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.activationTimeConstant" valueReference="77" description="Thelen2003 (muscleModel = thelen2003): activation_time_constant" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.deactivationTimeConstant" valueReference="78" description="Thelen2003 (muscleModel = thelen2003): deactivation_time_constant" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.04"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.minimumActivation" valueReference="79" description="Thelen2003 (muscleModel = thelen2003): minimum_activation: activation and excitation are clamped to [minimum_activation, 1]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.maxContractionVelocity" valueReference="80" description="Thelen2003 (muscleModel = thelen2003): max_contraction_velocity in optimal fiber lengths per second" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="thelen2003.maximumPennationAngle" valueReference="81" description="Thelen2003 (muscleModel = thelen2003): maximum_pennation_angle; fixes the minimum fiber length" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="1.4706289056333368"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.externalMoment" valueReference="50" description="External moment on the foot, dorsiflexion positive" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.angleIn" valueReference="51" description="Prescribed ankle angle, dorsiflexion positive (jointMode = prescribedKinematics; ignored otherwise). Also the initial angle in that mode" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.angularVelocityIn" valueReference="52" description="Prescribed ankle angular velocity, dorsiflexion positive (jointMode = prescribedKinematics; ignored otherwise); within a step the angle follows angleIn + angularVelocityIn*(t - t_k)" causality="input" variability="continuous">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.angle" valueReference="60" description="Ankle angle theta, dorsiflexion positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.angularVelocity" valueReference="61" description="Ankle angular velocity omega, dorsiflexion positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.moment" valueReference="62" description="Sum of the muscle moments, dorsiflexion positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.state.angle" valueReference="65" description="State: the ankle angle theta (in prescribedKinematics held at its initial value; the muscles follow ankle.angleIn)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="ankle.state.angularVelocity" valueReference="66" description="State: the ankle angular velocity omega (in prescribedKinematics held at its initial value; the muscles follow ankle.angularVelocityIn)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="der(ankle.state.angle)" valueReference="67" description="dtheta/dt" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="37"/>
    </ScalarVariable>
    <ScalarVariable name="der(ankle.state.angularVelocity)" valueReference="68" description="domega/dt" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="38"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.enabled" valueReference="100" description="Whether the soleus is in the network; a disabled muscle exerts nothing" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.maxIsometricForce" valueReference="101" description="F0 of the soleus" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="3549.0"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.optimalFiberLength" valueReference="102" description="L0 of the soleus" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.tendonSlackLength" valueReference="103" description="lts of the soleus" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.optimalPennationAngle" valueReference="104" description="alpha0: pennation angle of the soleus at optimal fiber length" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.4363323129985824"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.path.c0" valueReference="105" description="Coefficient c0 of the soleus's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.29139751683288073"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.path.c1" valueReference="106" description="Coefficient c1 of the soleus's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.04534370660494229"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.path.c2" valueReference="107" description="Coefficient c2 of the soleus's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.007806019569823896"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.path.c3" valueReference="108" description="Coefficient c3 of the soleus's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.006326981409095924"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.path.c4" valueReference="109" description="Coefficient c4 of the soleus's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0011784543079407415"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.initialActivation" valueReference="110" description="a(0) of the soleus when activationInitialization = given" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.initialTendonForce" valueReference="111" description="FT(0)/F0 of the soleus when fiberInitialization = tendonForce" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.excitation" valueReference="120" description="Excitation u (normalized EMG) of the soleus" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.activation" valueReference="130" description="Activation a of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.tendonForce" valueReference="131" description="Tendon force FT of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.fiberForce" valueReference="132" description="Fiber force (active + passive) of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.activeFiberForce" valueReference="133" description="Active fiber force of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.passiveFiberForce" valueReference="134" description="Passive fiber force of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.fiberLength" valueReference="135" description="Fiber length LM of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.normFiberLength" valueReference="136" description="Fiber length over L0 of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.fiberVelocity" valueReference="137" description="Fiber velocity dLM/dt, positive lengthening of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.tendonLength" valueReference="138" description="Tendon length lT of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.mtuLength" valueReference="139" description="Musculotendon length lMT of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.pennationAngle" valueReference="140" description="Pennation angle alpha of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.momentArm" valueReference="141" description="Moment arm r = -dlMT/dtheta of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.moment" valueReference="142" description="Moment r*FT, dorsiflexion positive of the soleus" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.state.activation" valueReference="150" description="State: activation a of the soleus (held while the muscle is disabled)" causality="local" variability="continuous" initial="calculated">
      <Real unit="1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="soleus.state.fiberLength" valueReference="151" description="State: fiber length LM of the soleus (musculotendon mode; in fiberLength mode and while disabled held at its initial value, the fiber follows the joint)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m" nominal="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="der(soleus.state.activation)" valueReference="152" description="da/dt of the soleus" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="67"/>
    </ScalarVariable>
    <ScalarVariable name="der(soleus.state.fiberLength)" valueReference="153" description="dLM/dt of the soleus (0 in fiberLength mode and while disabled)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="68"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.enabled" valueReference="200" description="Whether the gastrocnemius medialis is in the network; a disabled muscle exerts nothing" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.maxIsometricForce" valueReference="201" description="F0 of the gastrocnemius medialis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="1558.0"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.optimalFiberLength" valueReference="202" description="L0 of the gastrocnemius medialis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.06"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.tendonSlackLength" valueReference="203" description="lts of the gastrocnemius medialis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.39"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.optimalPennationAngle" valueReference="204" description="alpha0: pennation angle of the gastrocnemius medialis at optimal fiber length" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.29670597283903605"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.path.c0" valueReference="205" description="Coefficient c0 of the gastrocnemius medialis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.45070591539529126"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.path.c1" valueReference="206" description="Coefficient c1 of the gastrocnemius medialis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.04627246028914325"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.path.c2" valueReference="207" description="Coefficient c2 of the gastrocnemius medialis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.005326062546341797"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.path.c3" valueReference="208" description="Coefficient c3 of the gastrocnemius medialis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.007046945843611918"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.path.c4" valueReference="209" description="Coefficient c4 of the gastrocnemius medialis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.000816186695984113"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.initialActivation" valueReference="210" description="a(0) of the gastrocnemius medialis when activationInitialization = given" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.initialTendonForce" valueReference="211" description="FT(0)/F0 of the gastrocnemius medialis when fiberInitialization = tendonForce" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.excitation" valueReference="220" description="Excitation u (normalized EMG) of the gastrocnemius medialis" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.activation" valueReference="230" description="Activation a of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.tendonForce" valueReference="231" description="Tendon force FT of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.fiberForce" valueReference="232" description="Fiber force (active + passive) of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.activeFiberForce" valueReference="233" description="Active fiber force of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.passiveFiberForce" valueReference="234" description="Passive fiber force of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.fiberLength" valueReference="235" description="Fiber length LM of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.normFiberLength" valueReference="236" description="Fiber length over L0 of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.fiberVelocity" valueReference="237" description="Fiber velocity dLM/dt, positive lengthening of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.tendonLength" valueReference="238" description="Tendon length lT of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.mtuLength" valueReference="239" description="Musculotendon length lMT of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.pennationAngle" valueReference="240" description="Pennation angle alpha of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.momentArm" valueReference="241" description="Moment arm r = -dlMT/dtheta of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.moment" valueReference="242" description="Moment r*FT, dorsiflexion positive of the gastrocnemius medialis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.state.activation" valueReference="250" description="State: activation a of the gastrocnemius medialis (held while the muscle is disabled)" causality="local" variability="continuous" initial="calculated">
      <Real unit="1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="gasmed.state.fiberLength" valueReference="251" description="State: fiber length LM of the gastrocnemius medialis (musculotendon mode; in fiberLength mode and while disabled held at its initial value, the fiber follows the joint)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m" nominal="0.06"/>
    </ScalarVariable>
    <ScalarVariable name="der(gasmed.state.activation)" valueReference="252" description="da/dt of the gastrocnemius medialis" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="97"/>
    </ScalarVariable>
    <ScalarVariable name="der(gasmed.state.fiberLength)" valueReference="253" description="dLM/dt of the gastrocnemius medialis (0 in fiberLength mode and while disabled)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="98"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.enabled" valueReference="300" description="Whether the gastrocnemius lateralis is in the network; a disabled muscle exerts nothing" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.maxIsometricForce" valueReference="301" description="F0 of the gastrocnemius lateralis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="683.0"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.optimalFiberLength" valueReference="302" description="L0 of the gastrocnemius lateralis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.064"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.tendonSlackLength" valueReference="303" description="lts of the gastrocnemius lateralis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.38"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.optimalPennationAngle" valueReference="304" description="alpha0: pennation angle of the gastrocnemius lateralis at optimal fiber length" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.13962634015954636"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.path.c0" valueReference="305" description="Coefficient c0 of the gastrocnemius lateralis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.4470604432159143"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.path.c1" valueReference="306" description="Coefficient c1 of the gastrocnemius lateralis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.04719230250697834"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.path.c2" valueReference="307" description="Coefficient c2 of the gastrocnemius lateralis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.005840594027578147"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.path.c3" valueReference="308" description="Coefficient c3 of the gastrocnemius lateralis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.007137809703434099"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.path.c4" valueReference="309" description="Coefficient c4 of the gastrocnemius lateralis's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0008717051326403749"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.initialActivation" valueReference="310" description="a(0) of the gastrocnemius lateralis when activationInitialization = given" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.initialTendonForce" valueReference="311" description="FT(0)/F0 of the gastrocnemius lateralis when fiberInitialization = tendonForce" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.excitation" valueReference="320" description="Excitation u (normalized EMG) of the gastrocnemius lateralis" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.activation" valueReference="330" description="Activation a of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.tendonForce" valueReference="331" description="Tendon force FT of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.fiberForce" valueReference="332" description="Fiber force (active + passive) of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.activeFiberForce" valueReference="333" description="Active fiber force of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.passiveFiberForce" valueReference="334" description="Passive fiber force of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.fiberLength" valueReference="335" description="Fiber length LM of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.normFiberLength" valueReference="336" description="Fiber length over L0 of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.fiberVelocity" valueReference="337" description="Fiber velocity dLM/dt, positive lengthening of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.tendonLength" valueReference="338" description="Tendon length lT of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.mtuLength" valueReference="339" description="Musculotendon length lMT of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.pennationAngle" valueReference="340" description="Pennation angle alpha of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.momentArm" valueReference="341" description="Moment arm r = -dlMT/dtheta of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.moment" valueReference="342" description="Moment r*FT, dorsiflexion positive of the gastrocnemius lateralis" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.state.activation" valueReference="350" description="State: activation a of the gastrocnemius lateralis (held while the muscle is disabled)" causality="local" variability="continuous" initial="calculated">
      <Real unit="1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="gaslat.state.fiberLength" valueReference="351" description="State: fiber length LM of the gastrocnemius lateralis (musculotendon mode; in fiberLength mode and while disabled held at its initial value, the fiber follows the joint)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m" nominal="0.064"/>
    </ScalarVariable>
    <ScalarVariable name="der(gaslat.state.activation)" valueReference="352" description="da/dt of the gastrocnemius lateralis" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="127"/>
    </ScalarVariable>
    <ScalarVariable name="der(gaslat.state.fiberLength)" valueReference="353" description="dLM/dt of the gastrocnemius lateralis (0 in fiberLength mode and while disabled)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="128"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.enabled" valueReference="400" description="Whether the tibialis anterior is in the network; a disabled muscle exerts nothing" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.maxIsometricForce" valueReference="401" description="F0 of the tibialis anterior" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="905.0"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.optimalFiberLength" valueReference="402" description="L0 of the tibialis anterior" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.098"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.tendonSlackLength" valueReference="403" description="lts of the tibialis anterior" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.223"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.optimalPennationAngle" valueReference="404" description="alpha0: pennation angle of the tibialis anterior at optimal fiber length" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.08726646259971647"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.path.c0" valueReference="405" description="Coefficient c0 of the tibialis anterior's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.30378197711173516"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.path.c1" valueReference="406" description="Coefficient c1 of the tibialis anterior's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.04204461661933878"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.path.c2" valueReference="407" description="Coefficient c2 of the tibialis anterior's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="-0.004636330078195738"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.path.c3" valueReference="408" description="Coefficient c3 of the tibialis anterior's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.004629960931529099"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.path.c4" valueReference="409" description="Coefficient c4 of the tibialis anterior's musculotendon length lMT = sum c_j*theta^j (theta in rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0016558434614523233"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.initialActivation" valueReference="410" description="a(0) of the tibialis anterior when activationInitialization = given" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.initialTendonForce" valueReference="411" description="FT(0)/F0 of the tibialis anterior when fiberInitialization = tendonForce" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.excitation" valueReference="420" description="Excitation u (normalized EMG) of the tibialis anterior" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.activation" valueReference="430" description="Activation a of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.tendonForce" valueReference="431" description="Tendon force FT of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.fiberForce" valueReference="432" description="Fiber force (active + passive) of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.activeFiberForce" valueReference="433" description="Active fiber force of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.passiveFiberForce" valueReference="434" description="Passive fiber force of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.fiberLength" valueReference="435" description="Fiber length LM of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.normFiberLength" valueReference="436" description="Fiber length over L0 of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.fiberVelocity" valueReference="437" description="Fiber velocity dLM/dt, positive lengthening of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.tendonLength" valueReference="438" description="Tendon length lT of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.mtuLength" valueReference="439" description="Musculotendon length lMT of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.pennationAngle" valueReference="440" description="Pennation angle alpha of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.momentArm" valueReference="441" description="Moment arm r = -dlMT/dtheta of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.moment" valueReference="442" description="Moment r*FT, dorsiflexion positive of the tibialis anterior" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.state.activation" valueReference="450" description="State: activation a of the tibialis anterior (held while the muscle is disabled)" causality="local" variability="continuous" initial="calculated">
      <Real unit="1" nominal="1"/>
    </ScalarVariable>
    <ScalarVariable name="tibant.state.fiberLength" valueReference="451" description="State: fiber length LM of the tibialis anterior (musculotendon mode; in fiberLength mode and while disabled held at its initial value, the fiber follows the joint)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m" nominal="0.098"/>
    </ScalarVariable>
    <ScalarVariable name="der(tibant.state.activation)" valueReference="452" description="da/dt of the tibialis anterior" causality="local" variability="continuous" initial="calculated">
      <Real unit="1/s" derivative="157"/>
    </ScalarVariable>
    <ScalarVariable name="der(tibant.state.fiberLength)" valueReference="453" description="dLM/dt of the tibialis anterior (0 in fiberLength mode and while disabled)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="158"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
      <Unknown index="150"/>
      <Unknown index="151"/>
      <Unknown index="152"/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
    </Outputs>
    <Derivatives>
      <Unknown index="39" dependencies="38"/>
      <Unknown index="40" dependencies="31 37 38 67 68 97 98 127 128 157 158"/>
      <Unknown index="69" dependencies="53 67"/>
      <Unknown index="70" dependencies="32 33 37 38 67 68"/>
      <Unknown index="99" dependencies="83 97"/>
      <Unknown index="100" dependencies="32 33 37 38 97 98"/>
      <Unknown index="129" dependencies="113 127"/>
      <Unknown index="130" dependencies="32 33 37 38 127 128"/>
      <Unknown index="159" dependencies="143 157"/>
      <Unknown index="160" dependencies="32 33 37 38 157 158"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="12"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
      <Unknown index="150"/>
      <Unknown index="151"/>
      <Unknown index="152"/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="160"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
