<?xml version="1.0" encoding="UTF-8" ?>
<!-- 2-D lid-driven cavity (Ghia, Ghia & Shin 1982; spec/isph.md 13.6): unit square cavity,
     lid speed U = 1 m/s, rho0 = 1, Re = U L / nu = 100 (nu = 0.01 m^2/s; Re = 1000 is the
     same case with Visco 0.001), no gravity, no free surface (enclosed flow).
     Lattice on multiples of dp from the origin, as in 03_Poiseuille: the wall particles sit at
     x = 0 and x = 1 + dp (sides) and z = 0 (floor), the lid's first row at z = 1 + dp, and the
     fluid fills dp ... 1 in x and z (1/dp particles a side). The wall surfaces lie half a
     spacing off the wall particles, so the cavity is [dp/2, 1 + dp/2]^2, exactly 1 m a side.
     The lid is a moving block (mk 1) drawn with four layers (the kernel support plus dp/2 of
     h = 1.3 dp, so no generated dummies are needed behind it) and much longer than the cavity:
     it slides along +x with mvrect and starts LidRun m upstream, so it still covers the cavity
     and the kernel support around the side walls' top ends at t = LidRun / U. Runs longer
     than LidRun would uncover the cavity's left corner. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="0" units_comment="m/s^2" />
            <rhop0 value="1" units_comment="kg/m^3" />
            <hswl value="0" auto="true" units_comment="metres (m)" />
            <gamma value="7" />
            <speedsystem value="1" auto="false" comment="U (no gravity: set, not derived)" />
            <coefsound value="20" />
            <speedsound value="0" auto="true" />
            <hdp value="1.3" comment="Smoothing length h = hdp*dp" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <predefinition>
                <newvarcte LidRun="40" _rem="lid travel the case is drawn for (m): TimeMax at most LidRun/U" />
                <newvarcte LidPad="0.2" _rem="lid overhang beyond both side walls (m), more than the kernel support" />
            </predefinition>
            <definition dp="0.025" units_comment="metres (m)">
                <pointref x="0" y="0" z="0" />
                <pointmin x="-41" y="0" z="0" />
                <pointmax x="1.5" y="0" z="1.2" />
            </definition>
            <commands>
                <mainlist>
                    <setmkfluid mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="#Dp" y="-1" z="#Dp" />
                        <size x="#1-Dp/2" y="2" z="#1-Dp/2" />
                    </drawbox>
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>bottom | left | right</boxfill>
                        <point x="0" y="-1" z="0" />
                        <size x="#1+Dp" y="2" z="#1+Dp/2" />
                    </drawbox>
                    <setmkbound mk="1" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="#-LidRun-LidPad" y="-1" z="#1+Dp" />
                        <size x="#LidRun+2*LidPad+1+Dp" y="2" z="#3*Dp+Dp/2" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="1">
                <begin mov="1" start="0" />
                <mvrect id="1" duration="1000" comment="the lid slides at U along +x">
                    <vel x="1" y="0" z="0" />
                </mvrect>
            </objreal>
        </motion>
    </casedef>
    <execution>
        <parameters>
            <parameter key="Kernel" value="2" comment="Interaction Kernel 1:Cubic Spline, 2:Wendland" />
            <parameter key="ViscoTreatment" value="3" comment="3:Laminar" />
            <parameter key="Visco" value="0.01" comment="nu (m^2/s): Re = U L / nu = 100" />
            <parameter key="ViscoBoundFactor" value="1" />
            <parameter key="Boundary" value="2" comment="Boundary method 1:DBC, 2:mDBC" />
            <parameter key="SlipMode" value="2" comment="no-slip walls (ISPH: mirrored wall velocity)" />
            <parameter key="IsphFreeSurface" value="0" comment="isph only: no free-surface detection (enclosed flow)" />
            <parameter key="IsphDensitySource" value="0.05" comment="isph only: density-invariance source; without it the volume drift stops Re = 1000 at t = 4 s (docs/decisions.md)" />
            <parameter key="TimeMax" value="30" comment="steady within the profile tolerance by then (docs/validation.md)" units_comment="seconds" />
            <parameter key="TimeOut" value="0.5" units_comment="seconds" />
            <parameter key="RhopOutMin" value="0" />
            <parameter key="RhopOutMax" value="1000" />
        </parameters>
    </execution>
</case>
