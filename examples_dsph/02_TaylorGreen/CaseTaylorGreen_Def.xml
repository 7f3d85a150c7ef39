<?xml version="1.0" encoding="UTF-8" ?>
<!-- 2-D Taylor-Green vortex (spec/isph.md 13.4): unit square periodic in x and z, U = 1,
     rho0 = 1, nu = 0.01 (Re = 100), no walls, no gravity. The fluid fills the lattice nodes
     0, dp, ..., 1-dp, so the periodic domain (the particles' box +- dp/2, as in DualSPHysics) is
     [-dp/2, 1-dp/2]^2: one period of the vortex.
     GenCase cannot set the vortex as initial velocity; after gencase run
       isph initvel <out>/CaseTaylorGreen -velx:"-cos(2*pi()*x)*sin(2*pi()*z)" -velz:"sin(2*pi()*x)*cos(2*pi()*z)"
     (xCaseTaylorGreen_isph.sh does both). -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="0" comment="Gravitational acceleration" units_comment="m/s^2" />
            <rhop0 value="1" comment="Reference density of the fluid" units_comment="kg/m^3" />
            <hswl value="0" auto="true" comment="Maximum still water level to calculate speedofsound using coefsound" units_comment="metres (m)" />
            <gamma value="7" comment="Polytropic constant for water used in the state equation" />
            <speedsystem value="1" auto="false" comment="Maximum system speed: U" units_comment="m/s" />
            <coefsound value="10" comment="Coefficient to multiply speedsystem" />
            <speedsound value="0" auto="true" comment="Speed of sound to use in the simulation (by default speedofsound=coefsound*speedsystem)" />
            <hdp value="1.3" comment="Smoothing length h = hdp*dp" />
            <cflnumber value="0.2" comment="Coefficient to multiply dt" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.01" units_comment="metres (m)">
                <pointmin x="0" y="0" z="0" />
                <pointmax x="1" y="0" z="1" />
            </definition>
            <commands>
                <mainlist>
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="#1-Dp/2" y="2" z="#1-Dp/2" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <parameters>
            <parameter key="Kernel" value="2" comment="Interaction Kernel 1:Cubic Spline, 2:Wendland (default=2)" />
            <parameter key="ViscoTreatment" value="3" comment="Viscosity formulation 1:Artificial, 2:Laminar+SPS, 3:Laminar (default=1)" />
            <parameter key="Visco" value="0.01" comment="Kinematic viscosity nu = U L / Re" units_comment="m^2/s" />
            <parameter key="XZPeriodic" value="1" comment="Periodic in x and z" />
            <parameter key="IsphFreeSurface" value="0" comment="isph only: no free-surface detection (enclosed flow)" />
            <parameter key="IsphShiftCs" value="0.5" comment="isph only: shifting D = Cs h^2 (Lind's |u|-based form vanishes at the saddle points)" />
            <parameter key="TimeMax" value="2" comment="Time of simulation" units_comment="seconds" />
            <parameter key="TimeOut" value="0.05" comment="Time out data" units_comment="seconds" />
            <parameter key="RhopOutMin" value="0.7" comment="rho0 = 1: DualSPHysics's defaults 700/1300 would exclude every particle (WCSPH mode)" units_comment="kg/m^3" />
            <parameter key="RhopOutMax" value="1.3" units_comment="kg/m^3" />
        </parameters>
    </execution>
</case>
