<?xml version="1.0" encoding="utf-8"?>
<!-- Polarizing sheets in front of a camera that looks at black glass (n = 1.5) at Brewster's
     angle (56.31° at the image centre), under a uniform sky: the glass reflects s-polarized light
     there. The image's upper half is open; its lower half is three sheets side by side, at
     theta = 0° (transmitting the horizontal s light), 90° and 45°. A glint / Mitsuba 3
     cross-renderer scene (tests/it/mitsuba_xml.rs, tools/mitsuba_xml_reference.py). -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <integrator type="path">
        <integer name="max_depth" value="8"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world">
            <lookat origin="0, 1, 1.5" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="48"/>
            <integer name="height" value="32"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <emitter type="constant">
        <rgb name="radiance" value="1.0"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="10"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.5"/>
            <float name="ext_ior" value="1.0"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="10"/>
            <rotate x="1" angle="-90"/>
            <translate y="-0.01"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.0"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.056" y="0.06"/>
            <translate x="0.112" y="-0.06" z="0.3"/>
            <lookat origin="0, 1, 1.5" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <bsdf type="polarizer">
            <float name="theta" value="0"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.056" y="0.06"/>
            <translate x="0.0" y="-0.06" z="0.3"/>
            <lookat origin="0, 1, 1.5" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <bsdf type="polarizer">
            <float name="theta" value="90"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.056" y="0.06"/>
            <translate x="-0.112" y="-0.06" z="0.3"/>
            <lookat origin="0, 1, 1.5" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <bsdf type="polarizer">
            <float name="theta" value="45"/>
        </bsdf>
    </shape>
</scene>
