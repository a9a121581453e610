<?xml version="1.0" encoding="utf-8"?>
<!-- Anisotropic metals: the Cornell box of cornell-box.xml with a brushed aluminium floor (GGX alpha_u 0.05 along the floor's u, alpha_v 0.35), its uv turned 30 degrees about the normal, and a brushed gold sphere (alpha_u 0.35 along the longitude, alpha_v 0.05): anisotropic BSDFs follow the surface's dP/du, as in Mitsuba 3. The Cornell box in Mitsuba 3 XML. The geometry is Mitsuba 3's own cornell_box() test scene
     (mitsuba.cornell_box() in its Python package: walls as rectangles, the two boxes as cubes,
     the camera at z = 3.9 looking at the origin with fov 39.3077), written as XML; the
     reflectances and the light's radiance are the classic RGB values of the measured box
     (white 0.725 0.71 0.68, red 0.63 0.065 0.05, green 0.14 0.45 0.091, light 17 12 4).
     Every surface is twosided diffuse. The red wall is on the image's left (x = -1).
     Transform steps apply in the order written (first scale, then rotate, then translate).
     Render: lucent render scenes/cornell-box.xml -o cornell.png (or `mitsuba` itself). -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="resx" value="256"/>
    <default name="resy" value="256"/>

    <integrator type="path">
        <integer name="max_depth" value="8"/>
    </integrator>

    <sensor type="perspective">
        <string name="fov_axis" value="smaller"/>
        <float name="near_clip" value="0.001"/>
        <float name="far_clip" value="100.0"/>
        <float name="fov" value="39.3077"/>
        <transform name="to_world">
            <lookat origin="0, 0, 3.9" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$resx"/>
            <integer name="height" value="$resy"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <bsdf type="twosided" id="white">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.725, 0.71, 0.68"/>
        </bsdf>
    </bsdf>
    <bsdf type="twosided" id="red">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.63, 0.065, 0.05"/>
        </bsdf>
    </bsdf>
    <bsdf type="twosided" id="green">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.14, 0.45, 0.091"/>
        </bsdf>
    </bsdf>

    <!-- The light: a small rectangle just under the ceiling, facing down. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.23" y="0.19" z="0.19"/>
            <rotate x="1" angle="90"/>
            <translate x="0" y="0.99" z="0.01"/>
        </transform>
        <ref id="white"/>
        <emitter type="area">
            <rgb name="radiance" value="17, 12, 4"/>
        </emitter>
    </shape>

        <!-- The floor: brushed aluminium, the rectangle turned about its normal first so that its
         u (dP/du) runs at 30 degrees to the walls. -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate z="1" angle="30"/>
            <scale value="1.5"/>
            <rotate x="1" angle="-90"/>
            <translate y="-1"/>
        </transform>
        <bsdf type="roughconductor">
            <string name="material" value="Al"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha_u" value="0.05"/>
            <float name="alpha_v" value="0.35"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <rotate x="1" angle="90"/>
            <translate y="1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <translate z="-1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <rotate y="1" angle="-90"/>
            <translate x="1"/>
        </transform>
        <ref id="green"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <rotate y="1" angle="90"/>
            <translate x="-1"/>
        </transform>
        <ref id="red"/>
    </shape>

    <shape type="sphere">
        <point name="center" x="0" y="-0.45" z="-0.1"/>
        <float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <string name="material" value="Au"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha_u" value="0.35"/>
            <float name="alpha_v" value="0.05"/>
        </bsdf>
    </shape>
</scene>
