#!/usr/bin/env python3
"""Writes the small test models of tests/models/ (issue 28), each by hand from known values, so
that the loader tests can read back exactly what was written. Run from anywhere; rewrites the
files beside this script. The values the tests check are noted beside each file."""
import base64, json, os, struct, zlib

here = os.path.dirname(os.path.abspath(__file__))


def out(name, data, mode="w"):
    with open(os.path.join(here, name), mode) as f:
        f.write(data)


def png(w, h, rgba):
    """A tiny RGBA PNG, rows top first."""
    raw = b"".join(b"\0" + bytes(rgba[y * w * 4:(y + 1) * w * 4]) for y in range(h))
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


# 2x2 texture: red, green / blue, white (row 0 first).
TEX = png(2, 2, [255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255])

# ASCII PLY: a tetrahedron, 4 vertices with normals, uv and colours, 4 faces.
# Vertex 1 is (2,0,0) with colour (255,0,0) and uv (0.25, 0.75).
ply = """ply
format ascii 1.0
comment texview test model: a tetrahedron with normals, uv and colours
element vertex 4
property float x
property float y
property float z
property float nx
property float ny
property float nz
property float s
property float t
property uchar red
property uchar green
property uchar blue
element face 4
property list uchar int vertex_indices
end_header
0 0 0 -0.57735 -0.57735 -0.57735 0 0 255 255 255
2 0 0 1 0 0 0.25 0.75 255 0 0
0 2 0 0 1 0 0.5 0.5 0 255 0
0 0 2 0 0 1 1 1 0 0 255
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
"""
out("tetra_ascii.ply", ply)

# Binary STL: a cube [-1,1]^3 scaled to [0,2]x[0,4]x[0,6], 12 facets.
def cube_tris(sx, sy, sz):
    v = [(x, y, z) for x in (0, sx) for y in (0, sy) for z in (0, sz)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = []
    for a, b, c, d in quads:
        tris += [(v[a], v[b], v[c]), (v[a], v[c], v[d])]
    return tris

def normal(t):
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = t
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = cx - ax, cy - ay, cz - az
    n = (uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx)
    l = sum(k * k for k in n) ** 0.5
    return tuple(k / l for k in n)

tris = cube_tris(2, 4, 6)
stl = b"texview binary STL: box 2 x 4 x 6".ljust(80, b" ") + struct.pack("<I", len(tris))
for t in tris:
    stl += struct.pack("<3f", *normal(t)) + b"".join(struct.pack("<3f", *p) for p in t) + b"\0\0"
out("box_binary.stl", stl, "wb")

# ASCII STL: two triangles of a unit square at z = 0.
stl_ascii = """solid square
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 1 1 0
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 1 0
  vertex 0 1 0
 endloop
endfacet
endsolid square
"""
out("square_ascii.stl", stl_ascii)

# OFF: a quad (2 triangles) and a triangle: 3 triangles, bounds [0,3]x[0,1]x[0,0].
out("quad_tri.off", """OFF
# texview test model
5 2 0
0 0 0
1 0 0
1 1 0
0 1 0
3 1 0
4 0 1 2 3
3 1 4 2
""")

# glTF 2.0, y-up: one triangle with the vertex (0,1,0) at the top (z-up: (0,0,1)), normals +z
# (z-up: -y), uv (0,0) (1,0) (0,1) and COLOR_0, an embedded PNG texture and a base colour
# factor (1, 0.5, 0.25).
pos = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
nrm = [(0, 0, 1)] * 3
uv = [(0, 0), (1, 0), (0, 1)]
col = [(1, 0, 0), (0, 1, 0), (0, 0, 1)]
idx = [0, 1, 2]
def f32(rows):
    return b"".join(struct.pack("<%df" % len(r), *r) for r in rows)
parts = [f32(pos), f32(nrm), f32(uv), f32(col), struct.pack("<3H", *idx) + b"\0\0"]
offsets = []
blob = b""
for p in parts:
    offsets.append(len(blob))
    blob += p
def gltf_doc(buffer, image):
    views = [{"buffer": 0, "byteOffset": offsets[i], "byteLength": len(parts[i]) - (2 if i == 4 else 0)} for i in range(5)]
    doc = {
        "asset": {"version": "2.0", "generator": "texview make_models.py"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "COLOR_0": 3},
                                    "indices": 4, "material": 0}]}],
        "materials": [{"name": "tinted", "pbrMetallicRoughness": {"baseColorFactor": [1, 0.5, 0.25, 1],
                                                                 "baseColorTexture": {"index": 0},
                                                                 "metallicFactor": 0, "roughnessFactor": 0.5}}],
        "textures": [{"source": 0}], "images": [image],
        "buffers": [buffer], "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 4, "componentType": 5123, "count": 3, "type": "SCALAR"}],
    }
    return doc
doc = gltf_doc({"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()},
               {"uri": "data:image/png;base64," + base64.b64encode(TEX).decode()})
out("triangle.gltf", json.dumps(doc, indent=1) + "\n")

# The same as a .glb, the PNG in the BIN chunk behind the geometry.
img_offset = len(blob)
bin_blob = blob + TEX
while len(bin_blob) % 4:
    bin_blob += b"\0"
doc = gltf_doc({"byteLength": len(bin_blob)}, {"bufferView": 5, "mimeType": "image/png"})
doc["bufferViews"].append({"buffer": 0, "byteOffset": img_offset, "byteLength": len(TEX)})
js = json.dumps(doc).encode()
while len(js) % 4:
    js += b" "
glb = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(bin_blob))
glb += struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_blob), 0x004E4942) + bin_blob
out("triangle.glb", glb, "wb")

# Collada, Z_UP: one triangle with the vertex (0,0,1) at the top, diffuse (0.2, 0.4, 0.6).
out("triangle_zup.dae", """<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><up_axis>Z_UP</up_axis><unit name="meter" meter="1"/></asset>
  <library_effects>
    <effect id="blue-fx"><profile_COMMON><technique sid="common"><phong>
      <diffuse><color>0.2 0.4 0.6 1</color></diffuse>
    </phong></technique></profile_COMMON></effect>
  </library_effects>
  <library_materials><material id="blue" name="blue"><instance_effect url="#blue-fx"/></material></library_materials>
  <library_geometries>
    <geometry id="tri" name="tri"><mesh>
      <source id="tri-pos"><float_array id="tri-pos-array" count="9">0 0 0 1 0 0 0 0 1</float_array>
        <technique_common><accessor source="#tri-pos-array" count="3" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="tri-vtx"><input semantic="POSITION" source="#tri-pos"/></vertices>
      <triangles material="blue" count="1"><input semantic="VERTEX" source="#tri-vtx" offset="0"/><p>0 1 2</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene"><node id="n"><instance_geometry url="#tri">
      <bind_material><technique_common><instance_material symbol="blue" target="#blue"/></technique_common></bind_material>
    </instance_geometry></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
""")

# 3DS (z-up, as 3ds Max writes it): one object, one triangle with the vertex (0,0,1) at the top.
def chunk3ds(cid, payload):
    return struct.pack("<HI", cid, 6 + len(payload)) + payload
verts = chunk3ds(0x4110, struct.pack("<H", 3) + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 0, 1))
faces = chunk3ds(0x4120, struct.pack("<H", 1) + struct.pack("<4H", 0, 1, 2, 7))
mesh = chunk3ds(0x4100, verts + faces)
obj = chunk3ds(0x4000, b"tri\0" + mesh)
edit = chunk3ds(0x3D3D, chunk3ds(0x3D3E, struct.pack("<I", 3)) + obj)
out("triangle.3ds", chunk3ds(0x4D4D, chunk3ds(0x0002, struct.pack("<I", 3)) + edit), "wb")

# FBX 7.4 ASCII, y-up (UpAxis 1): one triangle with the vertex (0,1,0) at the top, diffuse red.
out("triangle_yup.fbx", """; FBX 7.4.0 project file
; texview test model
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7400
}
GlobalSettings:  {
	Version: 1000
	Properties70:  {
		P: "UpAxis", "int", "Integer", "",1
		P: "UpAxisSign", "int", "Integer", "",1
		P: "FrontAxis", "int", "Integer", "",2
		P: "FrontAxisSign", "int", "Integer", "",1
		P: "CoordAxis", "int", "Integer", "",0
		P: "CoordAxisSign", "int", "Integer", "",1
		P: "UnitScaleFactor", "double", "Number", "",1
	}
}
Objects:  {
	Geometry: 100, "Geometry::tri", "Mesh" {
		Vertices: *9 {
			a: 0,0,0,1,0,0,0,1,0
		}
		PolygonVertexIndex: *3 {
			a: 0,1,-3
		}
		GeometryVersion: 124
		LayerElementMaterial: 0 {
			Version: 101
			Name: ""
			MappingInformationType: "AllSame"
			ReferenceInformationType: "IndexToDirect"
			Materials: *1 {
				a: 0
			}
		}
		Layer: 0 {
			Version: 100
			LayerElement:  {
				Type: "LayerElementMaterial"
				TypedIndex: 0
			}
		}
	}
	Model: 200, "Model::tri", "Mesh" {
		Version: 232
	}
	Material: 300, "Material::red", "" {
		Version: 102
		ShadingModel: "phong"
		Properties70:  {
			P: "DiffuseColor", "Color", "", "A",1,0,0
		}
	}
}
Connections:  {
	C: "OO",100,200
	C: "OO",200,0
	C: "OO",300,200
}
""")
