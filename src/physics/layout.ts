/**
 * Names and strides shared by the solver, the mapping, the worker and the renderer.
 * Everything here is data: no behaviour, no DOM, no three.js.
 */

/** §3.1.2: the seven strings, in the order used everywhere (poses, traces, targets). */
export const STRING_NAMES = ['head', 'handL', 'handR', 'footL', 'footR', 'kneeL', 'kneeR'] as const;
export type StringName = (typeof STRING_NAMES)[number];
export const STRING_COUNT = STRING_NAMES.length;
export const S_HEAD = 0;
export const S_HAND_L = 1;
export const S_HAND_R = 2;
export const S_FOOT_L = 3;
export const S_FOOT_R = 4;
export const S_KNEE_L = 5;
export const S_KNEE_R = 6;

/** §3.1.1: 12 cylinders for the female build, 14 for the male build. */
export type BuildName = 'female' | 'male';
export const BUILDS: readonly BuildName[] = ['female', 'male'];
export const MAX_BODIES = 14;

/**
 * A pose frame is one Float64Array (exact times, and cheap: ~150 doubles):
 *   header (POSE_HEADER floats), then per body POSE_BODY_STRIDE floats (centre x,y,z,
 *   quaternion x,y,z,w), then per string POSE_STRING_STRIDE floats (top x,y,z, attachment
 *   x,y,z), then the control's centre and quaternion (POSE_CONTROL_STRIDE).
 * Units are SI, y up, the puppet faces +z at rest.
 */
export const POSE_BODY_STRIDE = 7;
export const POSE_STRING_STRIDE = 6;
export const POSE_CONTROL_STRIDE = 7;

/** Header slots. Times are seconds on the page's clock. */
export const PH_SIM_TIME = 0; // simulated time this pose shows
export const PH_BODY_COUNT = 1;
export const PH_FACING = 2; // radians about +y, 0 = facing +z
export const PH_EVENT_TIME = 3; // time stamp of the newest input event this pose includes (-1 if none)
export const PH_SEQ = 4; // frame number (wraps harmlessly, float32 is exact to 2^24)
export const PH_STEP_US = 5; // microseconds of solver work for this frame
export const PH_POSTED_AT = 6; // page-clock time (s) at which the worker posted this pose
export const PH_SPLIT = 7; // §4.1.2 the split the mapping uses now: the lowest note the right hand gets (tracked while following the hands)
export const POSE_HEADER = 8;

export const POSE_BODIES_OFFSET = POSE_HEADER;
export const POSE_STRINGS_OFFSET = POSE_BODIES_OFFSET + MAX_BODIES * POSE_BODY_STRIDE;
export const POSE_CONTROL_OFFSET = POSE_STRINGS_OFFSET + STRING_COUNT * POSE_STRING_STRIDE;
export const POSE_LENGTH = POSE_CONTROL_OFFSET + POSE_CONTROL_STRIDE;

/**
 * The envelope the mapping (§4.4) may ask of a string's top point, and the solver must
 * survive: the fastest a top point ever moves and the farthest it ever leaves its rest
 * point. The mapping clamps to these; the solver's stress tests drive them.
 */
export const MAX_TOP_SPEED = 6; // m/s
export const MAX_TOP_OFFSET = 0.6; // m from the rest top point
/** The fastest the mapping turns the whole control (§4.6), rad/s. */
export const MAX_TURN_SPEED = 6;
