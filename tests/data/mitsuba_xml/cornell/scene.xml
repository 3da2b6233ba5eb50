<?xml version="1.0" encoding="utf-8"?>
<!-- A Cornell box with diffuse walls (tabulated spectral reflectances), a smooth glass sphere
     (n = 1.5) and a rough gold sphere (Beckmann alpha = 0.06, which glint's importer matches by
     lobe width with a Harvey–Shack surface), lit by a ceiling lamp. A glint / Mitsuba 3
     cross-renderer scene (tests/it/mitsuba_xml.rs, tools/mitsuba_xml_reference.py). -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <integrator type="path">
        <integer name="max_depth" value="9"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="42"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world">
            <lookat origin="0, 1, 3.6" target="0, 1, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="48"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <bsdf type="diffuse" id="white">
        <spectrum name="reflectance" value="0.75"/>
    </bsdf>
    <bsdf type="diffuse" id="red">
        <spectrum name="reflectance" value="380:0.05, 560:0.05, 600:0.45, 640:0.65, 780:0.65"/>
    </bsdf>
    <bsdf type="diffuse" id="green">
        <spectrum name="reflectance" value="380:0.05, 460:0.07, 510:0.45, 560:0.45, 600:0.07, 780:0.05"/>
    </bsdf>

    <shape type="rectangle">  <!-- floor -->
        <transform name="to_world"><rotate x="1" angle="-90"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">  <!-- ceiling -->
        <transform name="to_world"><rotate x="1" angle="90"/><translate y="2"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">  <!-- back wall -->
        <transform name="to_world"><translate y="1" z="-1"/></transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">  <!-- left wall -->
        <transform name="to_world"><rotate y="1" angle="90"/><translate x="-1" y="1"/></transform>
        <ref id="red"/>
    </shape>
    <shape type="rectangle">  <!-- right wall -->
        <transform name="to_world"><rotate y="1" angle="-90"/><translate x="1" y="1"/></transform>
        <ref id="green"/>
    </shape>
    <shape type="rectangle">  <!-- ceiling lamp -->
        <transform name="to_world"><scale value="0.3"/><rotate x="1" angle="90"/><translate y="1.99"/></transform>
        <bsdf type="diffuse"><spectrum name="reflectance" value="0"/></bsdf>
        <emitter type="area"><spectrum name="radiance" value="15"/></emitter>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.4" y="0.4" z="0.1"/>
        <float name="radius" value="0.4"/>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.5"/>
            <float name="ext_ior" value="1.0"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.45" y="0.35" z="-0.3"/>
        <float name="radius" value="0.35"/>
        <bsdf type="roughconductor">
            <string name="material" value="Au"/>
            <string name="distribution" value="beckmann"/>
            <float name="alpha" value="0.06"/>
        </bsdf>
    </shape>
</scene>
