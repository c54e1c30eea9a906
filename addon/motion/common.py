"""What the motion-editing operators share: reading the named actions, refusing bad input with
a report (nothing created), writing the new action, assigning it only when asked."""
import math

from bpy.props import BoolProperty, StringProperty

from ..util import Progress
from .channels import Refused, assign, write_action


class MotionOperator:
    """Mixin: subclasses define compute(context) -> (Channels, like_action, keep_handles, message)
    raising Refused on bad input; execute writes the new action named `name` (default the
    subclass's default_name(self)), assigns it in place of `like` only with assign=True."""
    bl_options = {'REGISTER', 'UNDO'}

    name: StringProperty(name="New Action", default="", description="Name of the new action (default: derived)")
    assign: BoolProperty(name="Assign", default=False,
                         description="Make the new action active where the (first) input action is")

    @classmethod
    def poll(cls, context):
        return context.mode in {'OBJECT', 'POSE'}

    def execute(self, context):
        try:
            channels, like, keep_handles, message = self.compute(context)
        except Refused as ex:
            self.report({'ERROR'}, str(ex))
            return {'CANCELLED'}
        lines = 10 if len(channels.co) >= 200000 else 0  # console lines on long actions only
        with Progress(context, len(channels), self.bl_idname, lines=lines) as progress:
            new = write_action(self.name or self.default_name(), channels, like, keep_handles, progress)
        assigned = assign(new, like) if self.assign else 0
        self.report({'INFO'}, "%s: %s%s" % (new.name, message, ", assigned to %d" % assigned if self.assign else ""))
        return {'FINISHED'}


def unit_interval(value, what):
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise Refused("%s must be within [0, 1], got %r" % (what, value))
    return value
