<!-- Mitsuba's material-preview scene (tests/data/mitsuba/matpreview/matpreview.xml, from the
     mitsuba-data repository) with four changes for the glint / Mitsuba 3 cross-renderer test
     (tests/it/mitsuba_xml.rs, tools/mitsuba_xml_reference.py): a 48 x 36 film without the
     Gaussian reconstruction filter, max_depth 8, the plastic's nonlinear = true (glint sums the
     coat's internal reflections; Mitsuba's default linear form divides by 1 - F_i instead), and
     the plastic's rgb reflectance (0.940, 0.271, 0.361) replaced by a red spectrum: glint uplifts
     rgb by Smits 1999, Mitsuba by Jakob and Hanika 2019, and on this coat's internal-reflection
     series the two spectra of that colour differ by 11-14 % in R (measured).
     A checkerboard-textured diffuse floor and a plastic object under an environment map. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="width" value="48"/>
    <default name="height" value="36"/>
    <default name="max_depth" value="8"/>

    <integrator type="path">
        <integer name="max_depth" value="$max_depth"/>
    </integrator>

    <sensor type="perspective" id="camera">
        <string name="fov_axis" value="smaller" />
        <float name="focus_distance" value="6.0" />
        <float name="fov" value="28.8415" />
        <transform name="to_world">
            <lookat target="3.04072, -2.85176, 2.80939"
                    origin="3.69558, -3.46243, 3.25463"
                    up="-0.317366, 0.312466, 0.895346" />
        </transform>

        <sampler type="independent">
            <integer name="sample_count" value="$spp" />
        </sampler>

        <film type="hdrfilm" id="film">
            <integer name="width" value="$width" />
            <integer name="height" value="$height" />
            <string name="pixel_format" value="rgb" />
            <rfilter type="box" />
        </film>
    </sensor>

    <emitter type="envmap" id="emitter-envmap">
        <string name="filename" value="../../mitsuba/matpreview/envmap.exr" />
        <transform name="to_world">
            <rotate y="1" angle="-180" />
            <matrix value="-0.224951 -0.000001 -0.974370 0.000000 -0.974370 0.000000 0.224951 0.000000 0.000000 1.000000 -0.000001 8.870000 0.000000 0.000000 0.000000 1.000000" />
        </transform>
        <float name="scale" value="3" />
    </emitter>

    <bsdf type="diffuse" id="bsdf-diffuse">
        <rgb name="reflectance" value="0.18 0.18 0.18" />
    </bsdf>

    <texture type="checkerboard" id="texture-checkerboard">
        <rgb name="color0" value="0.4" />
        <rgb name="color1" value="0.2" />
        <transform name="to_uv">
            <scale x="8.000000" y="8.000000" />
        </transform>
    </texture>

    <bsdf type="diffuse" id="bsdf-plane">
        <ref name="reflectance" id="texture-checkerboard" />
    </bsdf>

    <bsdf type="plastic" id="bsdf-matpreview">
        <spectrum name="diffuse_reflectance" value="380:0.40, 450:0.38, 500:0.22, 550:0.20, 590:0.60, 620:0.90, 780:0.94" />
        <float name="int_ior" value="1.9" />
        <boolean name="nonlinear" value="true" />
    </bsdf>

    <shape type="serialized" id="shape-plane">
        <string name="filename" value="../../mitsuba/matpreview/matpreview.serialized" />
        <integer name="shape_index" value="0" />
        <transform name="to_world">
            <rotate z="1" angle="-4.3" />
            <matrix value="3.38818 -4.06354 0 -1.74958 4.06354 3.38818 0 1.43683 0 0 5.29076 -0.0120714 0 0 0 1" />
        </transform>
        <ref name="bsdf" id="bsdf-plane" />
    </shape>

    <shape type="serialized" id="shape-matpreview-interior">
        <string name="filename" value="../../mitsuba/matpreview/matpreview.serialized" />
        <integer name="shape_index" value="1" />
        <transform name="to_world">
            <matrix value="1 0 0 0 0 1 0 0 0 0 1 0.0252155 0 0 0 1" />
        </transform>
        <ref name="bsdf" id="bsdf-diffuse" />
    </shape>

    <shape type="serialized" id="shape-matpreview-exterior">
        <string name="filename" value="../../mitsuba/matpreview/matpreview.serialized" />
        <integer name="shape_index" value="2" />
        <transform name="to_world">
            <matrix value="0.614046 0.614047 0 -1.78814e-07 -0.614047 0.614046 0 2.08616e-07 0 0 0.868393 1.02569 0 0 0 1" />
            <translate z="0.01" />
        </transform>

        <ref name="bsdf" id="bsdf-matpreview" />
    </shape>

</scene>
