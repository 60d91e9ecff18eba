{%- for line in header %}{% if !loop.first %}
{% endif %}-- {{ line }}
{%- endfor %}
