// Linear blend skinning (viewer/skinning.py): a vertex's bind position
// blended by four palette matrices.  With `skinned` off, the model as loaded.
const int MAX_JOINTS = 128;
uniform bool skinned;
uniform mat4 joint_matrices[MAX_JOINTS];
in vec3 in_bind;
in ivec4 in_joints;
in vec4 in_weights;

mat4 skin_matrix() {
    return in_weights.x * joint_matrices[in_joints.x] + in_weights.y * joint_matrices[in_joints.y]
         + in_weights.z * joint_matrices[in_joints.z] + in_weights.w * joint_matrices[in_joints.w];
}
